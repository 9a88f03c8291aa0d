#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "common/test_data.hpp"
#include "footfall/core/error.hpp"
#include "footfall/io/run_record.hpp"
#include "report/synthetic_run.hpp"

using namespace footfall;

namespace {

void writeText(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p);
  out << text;
}

std::string errorOf(const auto& fn) {
  try {
    fn();
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::Input) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "expected an Error";
  return {};
}

void expectStepEq(const Footstep& a, const Footstep& b) {
  EXPECT_EQ(a.side, b.side);
  EXPECT_TRUE(a.position.isApprox(b.position, 1e-12));
  EXPECT_DOUBLE_EQ(a.yaw_rad, b.yaw_rad);
  EXPECT_TRUE(a.normal.isApprox(b.normal, 1e-12));
  EXPECT_EQ(a.region_id, b.region_id);
}

}  // namespace

TEST(RunRecord, RoundTripKeepsEveryPart) {
  const auto dir = test::tempDir("run-record");
  io::RunRecord rec = test::syntheticRun();
  rec.metrics.extra["batch"] = {{"id", 3}};
  rec.camera_trajectory = rec.trajectory;
  io::writeRunRecord(dir, rec);
  for (const char* f : {"metrics.json", "plans.jsonl", "footsteps.json", "heightmap.yaml", "heightmap.height.tiff",
                        "ground_truth_heightmap.yaml", "lidar_heightmap.yaml", "regions.json", "trajectory.txt",
                        "camera_trajectory.txt"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;

  const io::RunRecord back = io::readRunRecord(dir);
  const auto& m = back.metrics;
  EXPECT_EQ(m.course, "synthetic-blocks");
  EXPECT_EQ(m.perception, "stereo");
  EXPECT_TRUE(m.completed);
  EXPECT_EQ(m.steps, rec.metrics.steps);
  EXPECT_EQ(m.unsafe_steps, 1);
  EXPECT_DOUBLE_EQ(m.latency_ms.p95_ms, 33.3);
  ASSERT_EQ(m.stage_ms.size(), 3u);
  EXPECT_DOUBLE_EQ(m.stage_ms.at("planning").p50_ms, 15.0);
  ASSERT_TRUE(m.map_error_m.has_value());
  EXPECT_DOUBLE_EQ(m.map_error_m->std_m, rec.metrics.map_error_m->std_m);
  EXPECT_EQ(m.map_error_m->cells, rec.metrics.map_error_m->cells);
  EXPECT_EQ(m.extra.at("batch").at("id"), 3);

  ASSERT_EQ(back.replans.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& a = back.replans[i];
    const auto& b = rec.replans[i];
    EXPECT_EQ(a.index, b.index);
    EXPECT_DOUBLE_EQ(a.time_s, b.time_s);
    EXPECT_EQ(a.swing_side, b.swing_side);
    ASSERT_EQ(a.predicted_stance.size(), 2u);
    expectStepEq(a.predicted_stance[1], b.predicted_stance[1]);
    ASSERT_EQ(a.plan.steps.size(), b.plan.steps.size());
    for (std::size_t k = 0; k < a.plan.steps.size(); ++k) expectStepEq(a.plan.steps[k], b.plan.steps[k]);
    EXPECT_EQ(a.regions.regions.size(), b.regions.regions.size());
    EXPECT_TRUE(a.regions.regions[0].b.isApprox(b.regions.regions[0].b));
    EXPECT_EQ(a.solver.solver, "miqp-bnb");
    EXPECT_EQ(a.solver.nodes, b.solver.nodes);
    EXPECT_DOUBLE_EQ(a.stage_ms.at("planning"), b.stage_ms.at("planning"));
    ASSERT_TRUE(a.T_world_camera.has_value());
    EXPECT_TRUE(a.T_world_camera->isApprox(*b.T_world_camera, 1e-9));
    ASSERT_TRUE(a.goal.has_value());
    EXPECT_TRUE(a.accepted);
    EXPECT_EQ(a.vantage, b.vantage);
    EXPECT_EQ(a.used_footholds, b.used_footholds);
  }
  EXPECT_TRUE(back.replans[1].vantage);
  EXPECT_TRUE(back.replans[2].used_footholds);
  EXPECT_FALSE(back.replans[0].vantage || back.replans[0].used_footholds);

  ASSERT_EQ(back.steps.size(), rec.steps.size());
  EXPECT_FALSE(back.steps[5].safety.safe);
  EXPECT_DOUBLE_EQ(back.steps[5].safety.supported_fraction, 0.82);
  EXPECT_DOUBLE_EQ(back.steps[5].safety.height_error_m, 0.031);
  expectStepEq(back.steps[7].step, rec.steps[7].step);
  ASSERT_TRUE(back.steps[7].commanded.has_value());
  expectStepEq(*back.steps[7].commanded, *rec.steps[7].commanded);

  ASSERT_EQ(back.trajectory.size(), rec.trajectory.size());
  EXPECT_NEAR(back.trajectory[10].time_s, 2.5, 1e-9);
  EXPECT_TRUE(back.trajectory[10].T_world_body.translation().isApprox(rec.trajectory[10].T_world_body.translation(), 1e-6));
  EXPECT_EQ(back.camera_trajectory.size(), rec.trajectory.size());
  ASSERT_TRUE(back.ground_truth && back.lidar);
  EXPECT_EQ(back.heightmap.geometry, rec.heightmap.geometry);
  EXPECT_EQ(back.regions.regions.size(), rec.regions.regions.size());
}

TEST(RunRecord, OptionalFilesMayBeAbsent) {
  const auto dir = test::tempDir("run-record-min");
  io::RunRecord rec = test::syntheticRun();
  rec.ground_truth.reset();
  rec.lidar.reset();
  io::writeRunRecord(dir, rec);
  std::filesystem::remove(dir / "plans.jsonl");
  std::filesystem::remove(dir / "trajectory.txt");
  const io::RunRecord back = io::readRunRecord(dir);
  EXPECT_FALSE(back.ground_truth.has_value());
  EXPECT_FALSE(back.lidar.has_value());
  EXPECT_TRUE(back.replans.empty());
  EXPECT_TRUE(back.trajectory.empty());
  EXPECT_EQ(back.steps.size(), rec.steps.size());
}

TEST(RunRecord, PlansErrorsNameFileAndLine) {
  const auto dir = test::tempDir("run-record-plans");
  const io::RunRecord rec = test::syntheticRun();
  io::writePlans(dir / "plans.jsonl", rec.replans);
  std::ifstream in(dir / "plans.jsonl");
  std::string l1, l2, l3;
  std::getline(in, l1), std::getline(in, l2), std::getline(in, l3);
  // Line 3 malformed JSON.
  writeText(dir / "bad1.jsonl", l1 + "\n" + l2 + "\n{\"index\": 2,\n");
  std::string msg = errorOf([&] { io::readPlans(dir / "bad1.jsonl"); });
  EXPECT_NE(msg.find("bad1.jsonl:3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("malformed JSON"), std::string::npos) << msg;
  // Line 2 (after a blank line 2, so physical line 3) has a bad footstep side.
  Json j = Json::parse(l2);
  j["plan"]["steps"][1]["side"] = "middle";
  writeText(dir / "bad2.jsonl", l1 + "\n\n" + j.dump() + "\n");
  msg = errorOf([&] { io::readPlans(dir / "bad2.jsonl"); });
  EXPECT_NE(msg.find("bad2.jsonl:3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("plan.steps[1].side"), std::string::npos) << msg;
  // A region with a non-finite bound.
  j = Json::parse(l1);
  j["regions"]["regions"][0]["b"][0] = "x";
  writeText(dir / "bad3.jsonl", j.dump() + "\n");
  msg = errorOf([&] { io::readPlans(dir / "bad3.jsonl"); });
  EXPECT_NE(msg.find("bad3.jsonl:1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("regions[0]"), std::string::npos) << msg;
}

TEST(RunRecord, TrajectoryErrorsNameFileAndLine) {
  const auto dir = test::tempDir("run-record-traj");
  writeText(dir / "t1.txt", "# header\n0.0 0 0 0 0 0 0 1\n0.1 0 0 0 0 0 0\n");
  std::string msg = errorOf([&] { io::readTrajectory(dir / "t1.txt"); });
  EXPECT_NE(msg.find("t1.txt:3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("expected 8 values"), std::string::npos) << msg;
  writeText(dir / "t2.txt", "0.0 0 0 0 0 0 0 1\n0.1 0 abc 0 0 0 0 1\n");
  msg = errorOf([&] { io::readTrajectory(dir / "t2.txt"); });
  EXPECT_NE(msg.find("t2.txt:2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'abc'"), std::string::npos) << msg;
  writeText(dir / "t3.txt", "1.0 0 0 0 0 0 0 1\n0.5 0 0 0 0 0 0 1\n");
  msg = errorOf([&] { io::readTrajectory(dir / "t3.txt"); });
  EXPECT_NE(msg.find("t3.txt:2"), std::string::npos) << msg;
  writeText(dir / "t4.txt", "1.0 0 0 0 nan 0 0 1\n");
  msg = errorOf([&] { io::readTrajectory(dir / "t4.txt"); });
  EXPECT_NE(msg.find("not finite"), std::string::npos) << msg;
  // Quaternions are normalised on read.
  writeText(dir / "ok.txt", "\n2.0 1 2 3 0 0 0 2\n");
  const auto s = io::readTrajectory(dir / "ok.txt");
  ASSERT_EQ(s.size(), 1u);
  EXPECT_TRUE(s[0].T_world_body.linear().isApprox(Eigen::Matrix3d::Identity()));
  EXPECT_TRUE(s[0].T_world_body.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
}

TEST(RunRecord, MetricsAndFootstepsErrorsNameTheField) {
  const auto dir = test::tempDir("run-record-metrics");
  writeText(dir / "metrics.json", R"({"steps": -3})");
  std::string msg = errorOf([&] { io::readMetrics(dir / "metrics.json"); });
  EXPECT_NE(msg.find("metrics.json.steps"), std::string::npos) << msg;
  writeText(dir / "m2.json", R"({"map_error_m": {"mean": 0.01}})");
  msg = errorOf([&] { io::readMetrics(dir / "m2.json"); });
  EXPECT_NE(msg.find("map_error_m: missing 'std'"), std::string::npos) << msg;
  writeText(dir / "f.json", R"({"format": "footfall-footsteps", "version": 1, "steps": [
    {"side": "left", "position": [0, 0, 0], "yaw_rad": 0},
    {"side": "right", "position": [0, 0], "yaw_rad": 0}]})");
  msg = errorOf([&] { io::readFootsteps(dir / "f.json"); });
  EXPECT_NE(msg.find("steps[1].position"), std::string::npos) << msg;
  writeText(dir / "f2.json", R"({"format": "footfall-footsteps", "version": 1, "steps": [
    {"side": "left", "position": [0, 0, 0], "yaw_rad": 0, "safety": {"supported_fraction": 1.5}}]})");
  msg = errorOf([&] { io::readFootsteps(dir / "f2.json"); });
  EXPECT_NE(msg.find("supported_fraction"), std::string::npos) << msg;
  writeText(dir / "f3.json", R"({"format": "footfall-footsteps", "version": 1, "steps": [
    {"side": "left", "position": [0, 0, 0], "yaw_rad": 0, "commanded": {"side": "left", "position": [0, "x", 0], "yaw_rad": 0}}]})");
  msg = errorOf([&] { io::readFootsteps(dir / "f3.json"); });
  EXPECT_NE(msg.find("steps[0].commanded.position"), std::string::npos) << msg;
  msg = errorOf([&] { io::readRunRecord(dir / "missing"); });
  EXPECT_NE(msg.find("does not exist"), std::string::npos) << msg;
  std::filesystem::remove(dir / "metrics.json");
  msg = errorOf([&] { io::readRunRecord(dir); });
  EXPECT_NE(msg.find("no metrics.json"), std::string::npos) << msg;
}
