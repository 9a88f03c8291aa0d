# report_probe: opens a report.html in headless Chromium and reports its size, its opening time
# and any page errors, and can save a screenshot (used by `make demo` and for docs/images/).
add_executable(report_probe report_probe.cpp)
set_target_properties(report_probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
target_include_directories(report_probe PRIVATE "${CMAKE_SOURCE_DIR}/tests")
target_link_libraries(report_probe PRIVATE footfall CLI11::CLI11)
footfall_set_warnings(report_probe)
