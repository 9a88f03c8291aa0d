# Helpers shared by every module's CMakeLists.txt.

function(footfall_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(FOOTFALL_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(FOOTFALL_SANITIZE)
    # Sanitizer instrumentation makes g++ 12 report false maybe-uninitialized warnings inside
    # libstdc++ (std::regex, std::function); they stay warnings in this build only.
    target_compile_options(${target} PUBLIC -fsanitize=address,undefined -fno-omit-frame-pointer
                                            -fno-sanitize-recover=undefined -Wno-error=maybe-uninitialized)
    target_link_options(${target} PUBLIC -fsanitize=address,undefined)
  endif()
endfunction()

# footfall_add_module(<name> DEPENDS <footfall modules...> LIBS <external targets...>)
# Compiles every src/<name>/*.cpp into footfall_<name>. Public headers live in
# include/footfall/<name>/. Only the listed modules may be included (DESIGN.md §2).
function(footfall_add_module name)
  cmake_parse_arguments(ARG "" "" "DEPENDS;LIBS;PRIVATE_LIBS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
  add_library(footfall_${name} STATIC ${sources})
  target_include_directories(footfall_${name} PUBLIC "${CMAKE_SOURCE_DIR}/include"
                                              PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  foreach(dep IN LISTS ARG_DEPENDS)
    target_link_libraries(footfall_${name} PUBLIC footfall_${dep})
  endforeach()
  target_link_libraries(footfall_${name} PUBLIC ${ARG_LIBS} PRIVATE ${ARG_PRIVATE_LIBS})
  set_target_properties(footfall_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  footfall_set_warnings(footfall_${name})
  footfall_unity_build(footfall_${name} 4)
endfunction()

# footfall_unity_build(<target> <sources per combined translation unit>): with FOOTFALL_UNITY_BUILD,
# the target's sources are compiled in batches (0: all in one). Sources must then not clash in
# their anonymous namespaces.
function(footfall_unity_build target batch)
  if(FOOTFALL_UNITY_BUILD)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${batch})
  endif()
endfunction()
