find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per module folder: tests/<module>/*.cpp -> test_<module>.
# Folders other than modules (cli) follow the same rule. Each test is labelled with its
# folder and named <folder>.<Suite>.<Test>; the ASan run skips the labels browser and slow.
function(footfall_add_test_folder folder)
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp")
  if(NOT sources)
    return()
  endif()
  add_executable(test_${folder} ${sources})
  target_include_directories(test_${folder} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_link_libraries(test_${folder} PRIVATE footfall GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_${folder} PRIVATE
    FOOTFALL_TEST_DATA_DIR="${FOOTFALL_DATA_DIR}"
    FOOTFALL_TEST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    FOOTFALL_CLI_PATH="$<TARGET_FILE:footfall_cli>")
  footfall_set_warnings(test_${folder})
  footfall_unity_build(test_${folder} 4)
  add_dependencies(test_${folder} footfall_cli)
  # The slow folders' tests take minutes each: a high COST makes ctest -j start them first even
  # on a fresh build tree (no timing history), so that none of them is left to run alone at the end.
  set(properties LABELS ${folder})
  if(folder MATCHES "_slow$")
    list(APPEND properties COST 1000)
  endif()
  gtest_discover_tests(test_${folder} DISCOVERY_TIMEOUT 60 TEST_PREFIX "${folder}." PROPERTIES ${properties})
endfunction()

file(GLOB test_folders LIST_DIRECTORIES true RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach(folder IN LISTS test_folders)
  if(NOT IS_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/${folder}" OR folder STREQUAL "common")
    continue()
  endif()
  # Under the sanitizers only the fast tests run (ctest -LE "browser|slow"): building the others
  # would cost minutes of instrumented compilation for nothing.
  if(FOOTFALL_SANITIZE AND (folder STREQUAL "browser" OR folder MATCHES "_slow$"))
    continue()
  endif()
  footfall_add_test_folder(${folder})
endforeach()
