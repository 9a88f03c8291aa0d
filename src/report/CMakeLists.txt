find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)

footfall_add_module(report DEPENDS core eval io LIBS opencv_core opencv_imgcodecs PRIVATE_LIBS PkgConfig::CAIRO)

# The 3D viewer (viewer/, three.js) is bundled by esbuild into one classic script that
# report.html embeds. It needs npm at build time; without npm report.html still carries the
# stats and the figures, and says that the 3D view was not built.
find_program(FOOTFALL_NPM npm)
option(FOOTFALL_BUILD_VIEWER "Bundle the report's 3D viewer with npm + esbuild" ON)
set(viewer_dir "${CMAKE_SOURCE_DIR}/viewer")
if(FOOTFALL_BUILD_VIEWER AND FOOTFALL_NPM)
  set(gen "${CMAKE_CURRENT_BINARY_DIR}/viewer")
  file(GLOB viewer_sources CONFIGURE_DEPENDS "${viewer_dir}/src/*.js")
  add_custom_command(
    OUTPUT "${gen}/npm-ci.stamp"
    COMMAND ${CMAKE_COMMAND} -DNPM=${FOOTFALL_NPM} -DVIEWER_DIR=${viewer_dir} -DSTAMP=${gen}/npm-ci.stamp
            -P "${CMAKE_CURRENT_SOURCE_DIR}/npm_ci.cmake"
    DEPENDS "${viewer_dir}/package.json" "${viewer_dir}/package-lock.json" "${CMAKE_CURRENT_SOURCE_DIR}/npm_ci.cmake"
    COMMENT "Installing the viewer's pinned npm packages (three, esbuild)"
    VERBATIM)
  add_custom_command(
    OUTPUT "${gen}/viewer.js"
    COMMAND "${viewer_dir}/node_modules/.bin/esbuild" "${viewer_dir}/src/main.js" --bundle --format=iife --minify
            --target=es2019 --log-level=warning "--outfile=${gen}/viewer.js"
    DEPENDS "${gen}/npm-ci.stamp" ${viewer_sources}
    WORKING_DIRECTORY "${viewer_dir}"
    COMMENT "Bundling the report viewer with esbuild"
    VERBATIM)
  add_custom_command(
    OUTPUT "${gen}/viewer_bundle.cpp"
    COMMAND ${CMAKE_COMMAND} -DINPUT=${gen}/viewer.js -DOUTPUT=${gen}/viewer_bundle.cpp
            -P "${CMAKE_CURRENT_SOURCE_DIR}/embed_viewer.cmake"
    DEPENDS "${gen}/viewer.js" "${CMAKE_CURRENT_SOURCE_DIR}/embed_viewer.cmake"
    COMMENT "Embedding the viewer bundle"
    VERBATIM)
  target_sources(footfall_report PRIVATE "${gen}/viewer_bundle.cpp")
  # One literal of ~0.5 MB: longer than the 64 KiB ISO C++ compilers must accept (g++ takes it).
  set_source_files_properties("${gen}/viewer_bundle.cpp" PROPERTIES COMPILE_OPTIONS "-Wno-overlength-strings")
  target_compile_definitions(footfall_report PRIVATE FOOTFALL_REPORT_VIEWER=1)
  message(STATUS "report: 3D viewer will be bundled with ${FOOTFALL_NPM}")
else()
  target_compile_definitions(footfall_report PRIVATE FOOTFALL_REPORT_VIEWER=0)
  message(STATUS "report: npm not found (or FOOTFALL_BUILD_VIEWER=OFF); report.html will have no 3D view")
endif()
