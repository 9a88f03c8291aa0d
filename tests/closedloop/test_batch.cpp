#include <unistd.h>

#include <fstream>

#include <gtest/gtest.h>

#include "footfall/closedloop/batch.hpp"
#include "footfall/core/error.hpp"

using namespace footfall;
using namespace footfall::closedloop;

TEST(Batch, SeedListsAndTheirErrors) {
  EXPECT_EQ(parseSeedList("1-5"), (std::vector<int>{1, 2, 3, 4, 5}));
  EXPECT_EQ(parseSeedList("7"), (std::vector<int>{7}));
  EXPECT_EQ(parseSeedList("3, 1,2-4"), (std::vector<int>{3, 1, 2, 4}));  // order kept, repeats dropped
  for (const char* bad : {"", "a", "5-2", "-3", "1,,2", "1-", "0-20000", "1.5"}) EXPECT_THROW(parseSeedList(bad), Error) << bad;
  EXPECT_EQ(parseNameList("stairs, flat", "--courses"), (std::vector<std::string>{"stairs", "flat"}));
  EXPECT_THROW(parseNameList("stairs,", "--courses"), Error);
}

TEST(Batch, RunsAreEveryCombinationWithDistinctFolders) {
  const auto runs = batchRuns({"stairs", "a/x.yaml", "b/x.yaml"}, {1, 2}, {"gt", "stereo"});
  ASSERT_EQ(runs.size(), 12u);
  EXPECT_EQ(runs[0].folder, "stairs-s1-gt");
  EXPECT_EQ(runs[1].folder, "stairs-s1-stereo");
  EXPECT_EQ(runs[2].folder, "stairs-s2-gt");
  EXPECT_EQ(runs[4].folder, "x-s1-gt");
  EXPECT_EQ(runs[8].folder, "x-s1-gt-2");  // same file name in another folder
}

TEST(Batch, SummaryGroupsCountCompletionsAndFailures) {
  std::vector<BatchRow> rows;
  for (int seed = 1; seed <= 3; ++seed) {
    BatchRow r;
    r.run = {"random", seed, "gt", "random-s" + std::to_string(seed) + "-gt"};
    r.metrics.completed = seed != 2;
    r.metrics.unsafe_steps = seed == 3 ? 1 : 0;
    r.metrics.steps = 20 + seed;
    r.metrics.latency_ms = {40.0 + seed, 60.0, 100.0 * seed};
    r.halt_reason = seed == 2 ? "stuck" : "end of course";
    rows.push_back(r);
  }
  const Json j = batchSummaryJson(rows);
  ASSERT_EQ(j["runs"].size(), 3u);
  ASSERT_EQ(j["groups"].size(), 1u);
  EXPECT_EQ(j["groups"][0]["completed"], 2);
  EXPECT_EQ(j["groups"][0]["runs"], 3);
  EXPECT_EQ(j["groups"][0]["unsafe_steps"], 1);
  EXPECT_DOUBLE_EQ(j["groups"][0]["latency_max_ms"].get<double>(), 300.0);
  const std::string md = batchSummaryMarkdown(rows);
  EXPECT_NE(md.find("| random | gt | 2 / 3 | 1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("**no**"), std::string::npos);
}

TEST(Batch, RefusesForeignOutputFoldersAndUnknownCourses) {
  const auto dir = std::filesystem::temp_directory_path() / ("footfall-batch-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  { std::ofstream(dir / "notes.txt") << "mine"; }
  BatchOptions options;
  options.out = dir;
  options.courses_dir = FOOTFALL_TEST_SOURCE_DIR "/configs/courses";
  EXPECT_THROW(runBatch(batchRuns({"stairs"}, {1}, {"gt"}), options), Error);
  EXPECT_TRUE(std::filesystem::exists(dir / "notes.txt"));
  options.out = dir / "fresh";
  EXPECT_THROW(runBatch(batchRuns({"no-such-course"}, {1}, {"gt"}), options), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "fresh"));  // nothing written before the courses load
  std::filesystem::remove_all(dir);
}
