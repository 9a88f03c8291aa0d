find_package(benchmark REQUIRED)
# One benchmark executable per bench/<name>.cpp -> bench_<name>. Peers (Open3D, PCL, ...) are
# only ever linked here.
file(GLOB bench_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
foreach(source IN LISTS bench_sources)
  get_filename_component(name ${source} NAME_WE)
  add_executable(bench_${name} ${source})
  target_link_libraries(bench_${name} PRIVATE footfall benchmark::benchmark)
  set_target_properties(bench_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bench")
  footfall_set_warnings(bench_${name})
endforeach()
