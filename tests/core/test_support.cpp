#include <cmath>
#include <fstream>
#include <limits>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "common/test_data.hpp"
#include "footfall/core/error.hpp"
#include "footfall/core/json.hpp"
#include "footfall/core/pose.hpp"
#include "footfall/core/profiler.hpp"
#include "footfall/core/progress.hpp"

using namespace footfall;

TEST(Profiler, PercentilesOnKnownSamples) {
  std::vector<double> v;
  for (int i = 1; i <= 100; ++i) v.push_back(i);
  EXPECT_DOUBLE_EQ(percentile(v, 0.5), 50.5);
  EXPECT_NEAR(percentile(v, 0.95), 95.05, 1e-12);
  EXPECT_DOUBLE_EQ(percentile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(percentile(v, 1.0), 100.0);
  EXPECT_TRUE(std::isnan(percentile({}, 0.5)));
  const StageStats s = computeStats(v);
  EXPECT_EQ(s.count, 100u);
  EXPECT_DOUBLE_EQ(s.mean_ms, 50.5);
  EXPECT_DOUBLE_EQ(s.max_ms, 100.0);
  EXPECT_DOUBLE_EQ(s.total_ms, 5050.0);
}

TEST(Profiler, ScopedTimersFromSeveralThreads) {
  Profiler p;
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&p] {
      for (int i = 0; i < 50; ++i) ScopedTimer timer(p, "work");
    });
  for (auto& t : threads) t.join();
  {
    ScopedTimer timer(p, "sleep");
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    const double ms = timer.stop();
    EXPECT_GE(ms, 4.0);
    EXPECT_DOUBLE_EQ(timer.stop(), ms);  // second stop does not record again
  }
  EXPECT_EQ(p.stats("work").count, 200u);
  EXPECT_EQ(p.stats("sleep").count, 1u);
  const Json j = p.toJson();
  EXPECT_EQ(j["work"]["count"].get<int>(), 200);
  EXPECT_GE(j["sleep"]["p50"].get<double>(), 4.0);
  EXPECT_EQ(p.stages(), (std::vector<std::string>{"sleep", "work"}));
}

TEST(Json, PoseAndVectorRoundTrip) {
  const Eigen::Isometry3d T = poseFromXYZRPY(1, 2, 3, 0.1, -0.2, 0.3);
  const Eigen::Isometry3d back = poseFromJson(toJson(T), "pose");
  EXPECT_LT(rotationDistance(T, back), 1e-12);
  EXPECT_LT(translationDistance(T, back), 1e-12);
  EXPECT_TRUE(vector3FromJson(toJson(Eigen::Vector3d(1, 2, 3)), "v").isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_THROW(vector3FromJson(Json::array({1, 2}), "v"), Error);
  EXPECT_THROW(vector2FromJson(Json::array({1, "a"}), "v"), Error);
  EXPECT_THROW(poseFromJson(Json::object(), "pose"), Error);
}

TEST(Json, MemberAndNumberReadersNameWhatIsWrong) {
  const Json j = {{"x", 1.5}, {"s", "text"}};
  EXPECT_DOUBLE_EQ(numberFromJson(memberFromJson(j, "x", "f.json"), "f.json.x"), 1.5);
  auto messageOf = [](auto&& f) {
    try {
      f();
    } catch (const Error& e) {
      EXPECT_EQ(e.category(), ErrorCategory::Input);
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(messageOf([&] { memberFromJson(j, "y", "f.json"); }), "f.json: missing 'y'");
  EXPECT_EQ(messageOf([&] { memberFromJson(Json::array({1}), "x", "f.json"); }), "f.json: expected an object");
  EXPECT_EQ(messageOf([&] { numberFromJson(j["s"], "f.json.s"); }), "f.json.s: expected a number");
  EXPECT_EQ(messageOf([&] { numberFromJson(Json(std::numeric_limits<double>::infinity()), "f.json.v"); }), "f.json.v: not finite");
}

TEST(Json, FilesAreWrittenAtomicallyAndErrorsNameTheFile) {
  const auto dir = test::tempDir("json");
  const auto file = dir / "sub" / "out.json";
  writeJsonFile(file, {{"a", 1}, {"b", {1.5, 2.5}}});
  const Json j = readJsonFile(file);
  EXPECT_EQ(j["a"].get<int>(), 1);
  EXPECT_DOUBLE_EQ(j["b"][1].get<double>(), 2.5);
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir / "sub")) ++entries;
  EXPECT_EQ(entries, 1u);  // no temporary left behind

  std::ofstream(dir / "bad.json") << "{\"a\": [1, 2,}";
  try {
    readJsonFile(dir / "bad.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::Input);
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos);
  }
  EXPECT_THROW(readJsonFile(dir / "missing.json"), Error);
}

TEST(Progress, RenderShowsFractionAndCounts) {
  EXPECT_EQ(ProgressBar::render("fuse", 5, 10, 10), "fuse [#####     ]  50% 5/10");
  EXPECT_EQ(ProgressBar::render("x", 10, 10, 4), "x [####] 100% 10/10");
  EXPECT_EQ(ProgressBar::render("x", 0, 0, 4), "x [####] 100% 0/0");
  ProgressBar bar("test", 3, /*enabled=*/false);
  bar.advance();
  bar.advance(5);
  EXPECT_EQ(bar.done(), 3u);  // clamped to total
}

TEST(Errors, CategoriesMapToExitCodes) {
  EXPECT_EQ(exitCodeFor(ErrorCategory::Input), 2);
  EXPECT_EQ(exitCodeFor(ErrorCategory::Config), 2);
  EXPECT_EQ(exitCodeFor(ErrorCategory::Io), 1);
  EXPECT_EQ(exitCodeFor(ErrorCategory::Numeric), 1);
  EXPECT_EQ(exitCodeFor(ErrorCategory::Internal), 1);
  EXPECT_EQ(toString(ErrorCategory::Numeric), "numeric");
  try {
    fail(ErrorCategory::Io, "cannot read '{}' ({} bytes)", "x.bin", 12);
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "cannot read 'x.bin' (12 bytes)");
    EXPECT_EQ(e.category(), ErrorCategory::Io);
  }
}
