#pragma once
// Access to ../shared/data for tests. Tests that need it call FOOTFALL_REQUIRE_DATA("subdir"),
// which skips with a clear message when the folder is absent (outside this repository's CI).

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <string>
#include <system_error>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

namespace footfall::test {

inline std::filesystem::path dataRoot() {
  if (const char* env = std::getenv("FOOTFALL_DATA_DIR"); env && *env) return env;
  return FOOTFALL_TEST_DATA_DIR;
}

inline std::filesystem::path sourceRoot() { return FOOTFALL_TEST_SOURCE_DIR; }

/// Folders handed out by tempDir(), removed when the test process exits (set
/// FOOTFALL_KEEP_TEST_DIRS=1 to keep them for a look after a failure).
class TempDirRegistry {
 public:
  static TempDirRegistry& instance() {
    static TempDirRegistry registry;
    return registry;
  }
  void add(const std::filesystem::path& dir) {
    std::lock_guard lock(mutex_);
    dirs_.push_back(dir);
  }
  ~TempDirRegistry() {
    if (const char* keep = std::getenv("FOOTFALL_KEEP_TEST_DIRS"); keep && *keep && std::string(keep) != "0") return;
    for (const auto& dir : dirs_) {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  }

 private:
  TempDirRegistry() = default;
  std::mutex mutex_;
  std::vector<std::filesystem::path> dirs_;
};

/// A fresh, empty temporary folder for one test, removed when the test process exits.
inline std::filesystem::path tempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("footfall-test-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  TempDirRegistry::instance().add(dir);
  return dir;
}

}  // namespace footfall::test

#define FOOTFALL_REQUIRE_DATA(subdir)                                                                 \
  do {                                                                                                \
    if (!std::filesystem::is_directory(::footfall::test::dataRoot() / (subdir)))                      \
      GTEST_SKIP() << "shared data '" << (::footfall::test::dataRoot() / (subdir)).string()           \
                   << "' is absent; set FOOTFALL_DATA_DIR to run this test";                          \
  } while (0)
