# Turns the esbuild bundle into a C++ source holding it as one raw string literal.
file(READ "${INPUT}" script)
string(FIND "${script}" ")footfall_viewer\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "viewer bundle contains the raw-string delimiter; change it in embed_viewer.cmake")
endif()
string(LENGTH "${script}" length)
file(WRITE "${OUTPUT}.tmp"
"// Generated from viewer/ by src/report/embed_viewer.cmake: do not edit.\n"
"#include <cstddef>\n"
"namespace footfall::report::detail {\n"
"extern const char* const kViewerScript;\n"
"extern const std::size_t kViewerScriptSize;\n"
"const char* const kViewerScript = R\"footfall_viewer(${script})footfall_viewer\";\n"
"const std::size_t kViewerScriptSize = ${length};\n"
"}  // namespace footfall::report::detail\n")
file(RENAME "${OUTPUT}.tmp" "${OUTPUT}")
