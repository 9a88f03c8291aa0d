#pragma once
// Access to ../shared/data for tests. Tests that need it call FOOTFALL_REQUIRE_DATA("subdir"),
// which skips with a clear message when the folder is absent (outside this repository's CI).

#include <cstdlib>
#include <filesystem>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

namespace footfall::test {

inline std::filesystem::path dataRoot() {
  if (const char* env = std::getenv("FOOTFALL_DATA_DIR"); env && *env) return env;
  return FOOTFALL_TEST_DATA_DIR;
}

inline std::filesystem::path sourceRoot() { return FOOTFALL_TEST_SOURCE_DIR; }

/// A fresh, empty temporary folder for one test.
inline std::filesystem::path tempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("footfall-test-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace footfall::test

#define FOOTFALL_REQUIRE_DATA(subdir)                                                                 \
  do {                                                                                                \
    if (!std::filesystem::is_directory(::footfall::test::dataRoot() / (subdir)))                      \
      GTEST_SKIP() << "shared data '" << (::footfall::test::dataRoot() / (subdir)).string()           \
                   << "' is absent; set FOOTFALL_DATA_DIR to run this test";                          \
  } while (0)
