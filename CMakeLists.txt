cmake_minimum_required(VERSION 3.25)
project(footfall VERSION 0.1.0 DESCRIPTION "Continuous legged locomotion over uneven terrain from stereo fusion" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FOOTFALL_WERROR "Treat compiler warnings as errors" ON)
option(FOOTFALL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FOOTFALL_BUILD_TESTS "Build the unit and integration tests" ON)
option(FOOTFALL_BUILD_BENCH "Build the benchmarks" ON)
# Each module library and test folder compiles in combined translation units of four sources,
# the command-line app in one: every app source paid ~15 s for CLI11's header-only definitions
# and every test source for gtest, Eigen and OpenCV, so a fresh build takes far less.
# Off: one object per source file.
option(FOOTFALL_UNITY_BUILD "Compile the modules, the app and the tests as combined translation units" ON)
set(FOOTFALL_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "Shared evaluation data (tests that need it skip when it is absent)")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_SOURCE_DIR}/cmake")
include(FootfallModule)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# Modules in dependency order (DESIGN.md §2). Each folder declares its own dependencies;
# a module that is not present yet is simply skipped.
set(FOOTFALL_MODULES core stereo sim fusion terrain planning eval io report autonomy closedloop)
set(FOOTFALL_PRESENT_MODULES "")
foreach(module IN LISTS FOOTFALL_MODULES)
  if(EXISTS "${CMAKE_SOURCE_DIR}/src/${module}/CMakeLists.txt")
    add_subdirectory(src/${module})
    list(APPEND FOOTFALL_PRESENT_MODULES ${module})
  endif()
endforeach()

# Umbrella library: everything, plus the aggregate configuration that spans all modules.
add_library(footfall STATIC src/footfall_config.cpp)
target_include_directories(footfall PUBLIC "${CMAKE_SOURCE_DIR}/include")
foreach(module IN LISTS FOOTFALL_PRESENT_MODULES)
  target_link_libraries(footfall PUBLIC footfall_${module})
  string(TOUPPER ${module} module_upper)
  target_compile_definitions(footfall PUBLIC FOOTFALL_HAS_${module_upper}=1)
endforeach()
footfall_set_warnings(footfall)
include(GNUInstallDirs)
target_compile_definitions(footfall PRIVATE
  FOOTFALL_SOURCE_CONFIG_DIR="${CMAKE_SOURCE_DIR}/configs"
  FOOTFALL_INSTALL_CONFIG_DIR="${CMAKE_INSTALL_FULL_DATADIR}/footfall/configs")
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/footfall/configs)

add_subdirectory(apps/footfall)

if(FOOTFALL_BUILD_TESTS)
  # The sanitizer build runs the fast tests only (make asan): the browser probe and the slow
  # test folders are not built there.
  if(NOT FOOTFALL_SANITIZE)
    add_subdirectory(apps/report_probe)
  endif()
  enable_testing()
  add_subdirectory(tests)
endif()
if(FOOTFALL_BUILD_BENCH)
  add_subdirectory(bench)
endif()
