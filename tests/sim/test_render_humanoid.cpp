#include <cmath>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/run_cli.hpp"
#include "common/test_data.hpp"
#include "footfall/core/angles.hpp"
#include "footfall/core/error.hpp"
#include "footfall/core/pose.hpp"
#include "footfall/io/stereo_sequence.hpp"
#include "footfall/sim/humanoid.hpp"
#include "footfall/sim/reference_path.hpp"
#include "footfall/sim/render.hpp"
#include "footfall/sim/simulation.hpp"

namespace footfall::sim {
namespace {

Course blocksCourse() {
  return courseFromYaml(R"(
footfall_course: 1
name: blocks
boxes:
  - {center: [1.4, 0.2, 0.075]}
  - {center: [1.5, -0.3, 0.2], pitch_deg: 15}
  - {center: [2.0, 0.0, 0.15], size: [0.4, 0.6, 0.3]}
goal_x_m: 3
)",
                        "blocks.yaml");
}

SimConfig smallConfig(int size = 128, int spp = 1) {
  SimConfig c;
  c.camera.width_px = c.camera.height_px = size;
  c.camera.samples_per_pixel = spp;
  return c;
}

TEST(Render, GroundTruthDepthEqualsAnalyticRayIntersection) {
  const World world(courseFromYaml("footfall_course: 1\nname: flat\ngoal_x_m: 3\n", "flat.yaml"));
  const SimConfig config = smallConfig(96);
  const StereoRenderer renderer(world, config);
  const Eigen::Isometry3d T = cameraPoseLooking({0.3, -0.2, 1.5}, 0.3, degToRad(50.0));
  cv::Mat mask;
  const cv::Mat depth = renderer.renderDepth(world.staticScene(), T, &mask);
  const PinholeCamera& cam = renderer.rig().left;
  int checked = 0;
  for (int v = 0; v < cam.height; v += 7)
    for (int u = 0; u < cam.width; u += 5) {
      const Eigen::Vector3d d = T.linear() * cam.ray(u, v);
      if (d.z() >= -1e-6) {
        EXPECT_TRUE(std::isnan(depth.at<float>(v, u)));
        continue;
      }
      const double expected = -T.translation().z() / d.z();  // floor z = 0; ray(u, v) has z = 1
      EXPECT_NEAR(depth.at<float>(v, u), expected, 1e-5 * expected) << u << "," << v;
      ++checked;
    }
  EXPECT_GT(checked, 200);
  EXPECT_EQ(cv::countNonZero(mask), 0);
}

TEST(Render, SgbmDisparityOnARenderedPairMatchesGroundTruthDepth) {
  const World world(blocksCourse());
  SimConfig config = smallConfig(320, 4);
  const StereoRenderer renderer(world, config);
  const Eigen::Isometry3d T = cameraPoseLooking({0.3, 0.0, 1.4}, 0.0, degToRad(40.0));
  const StereoFrame f = renderer.render(world.staticScene(), T, 0);
  auto sgbm = cv::StereoSGBM::create(0, 64, 5, 8 * 25, 32 * 25, 1, 0, 10, 0, 0, cv::StereoSGBM::MODE_SGBM);
  cv::Mat disp16;
  sgbm->compute(f.left, f.right, disp16);
  const StereoRig& rig = renderer.rig();
  std::vector<double> normalized;
  int valid = 0, total = 0;
  for (int v = 8; v < disp16.rows - 8; ++v)
    for (int u = 72; u < disp16.cols - 8; ++u) {
      const float z = f.depth_gt.at<float>(v, u);
      if (!std::isfinite(z)) continue;
      // Skip depth discontinuities, where one pixel mixes two surfaces.
      const float zl = f.depth_gt.at<float>(v, u - 3), zr = f.depth_gt.at<float>(v, u + 3);
      if (std::abs(zl - z) > 0.05f * z || std::abs(zr - z) > 0.05f * z) continue;
      ++total;
      const double d = disp16.at<std::int16_t>(v, u) / 16.0;
      if (d <= 0) continue;
      ++valid;
      const double z_est = rig.depthFromDisparity(d);
      normalized.push_back(std::abs(z_est - z) / rig.depthSigma(z, 1.0));
    }
  ASSERT_GT(total, 10000);
  EXPECT_GT(static_cast<double>(valid) / total, 0.8);
  std::sort(normalized.begin(), normalized.end());
  // Errors are within the stereo model: half of them below 0.5 px of disparity, 90% below 1.5 px.
  // A wrong baseline, focal length or rectification would give a bias of several pixels.
  EXPECT_LT(normalized[normalized.size() / 2], 0.5);
  EXPECT_LT(normalized[normalized.size() * 9 / 10], 1.5);
}

TEST(Render, DeterministicForASeedAndDifferentAcrossSeeds) {
  const World world(blocksCourse());
  const Eigen::Isometry3d T = cameraPoseLooking({0.3, 0.0, 1.4}, 0.0, degToRad(40.0));
  SimConfig a = smallConfig(96, 4);
  a.threads = 2;
  SimConfig b = a;
  b.threads = 1;
  const StereoFrame f1 = StereoRenderer(world, a).render(world.staticScene(), T, 3);
  const StereoFrame f2 = StereoRenderer(world, b).render(world.staticScene(), T, 3);
  EXPECT_EQ(cv::norm(f1.left, f2.left, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(f1.right, f2.right, cv::NORM_INF), 0.0);
  SimConfig c = a;
  c.seed = 2;
  const StereoFrame f3 = StereoRenderer(world, c).render(world.staticScene(), T, 3);
  EXPECT_GT(cv::norm(f1.left, f3.left, cv::NORM_L1), 0.0);
  // Only noise and sample jitter differ: the images agree to a few grey levels on average.
  EXPECT_LT(cv::norm(f1.left, f3.left, cv::NORM_L1) / f1.left.total(), 12.0);
  // Textureless setting removes most of the image structure.
  SimConfig plain = a;
  plain.image.texture_contrast_scale = 0.0;
  plain.image.read_noise_e = 0.0;
  const StereoFrame f4 = StereoRenderer(world, plain).render(world.staticScene(), T, 3);
  cv::Scalar m1, s1, m4, s4;
  cv::Mat lap1, lap4;
  cv::Laplacian(f1.left, lap1, CV_32F);
  cv::Laplacian(f4.left, lap4, CV_32F);
  cv::meanStdDev(lap1, m1, s1);
  cv::meanStdDev(lap4, m4, s4);
  EXPECT_LT(s4[0], 0.7 * s1[0]);
}

TEST(Render, OverexposureSaturates) {
  const World world(blocksCourse());
  const Eigen::Isometry3d T = cameraPoseLooking({0.3, 0.0, 1.4}, 0.0, degToRad(40.0));
  SimConfig hdr = smallConfig(96);
  hdr.image.exposure = 4.0;
  const cv::Mat img = StereoRenderer(world, hdr).renderImage(world.staticScene(), T, 0, 0);
  EXPECT_GT(cv::countNonZero(img == 255), static_cast<int>(img.total() / 2));
}

class HumanoidTest : public ::testing::Test {
 protected:
  World world{courseFromYaml("footfall_course: 1\nname: flat\ngoal_x_m: 3\n", "flat.yaml")};
  RobotConfig robot;
  SimConfig sim = smallConfig();
};

TEST_F(HumanoidTest, EventsAndTimingFollowTheGait) {
  auto [l, r] = Humanoid::standingFeet(world.staticScene(), {0, 0}, 0.0, robot);
  EXPECT_NEAR(l.position.y(), 0.13, 1e-9);
  Humanoid h(robot, sim, world.staticScene(), l, r);
  std::vector<Footstep> plan;
  for (int i = 0; i < 3; ++i) {
    Footstep f;
    f.side = i % 2 == 0 ? Side::Left : Side::Right;
    f.position = {0.25 * (i + 1), f.side == Side::Left ? 0.13 : -0.13, 0.0};
    plan.push_back(f);
  }
  h.setPlan(plan);
  std::vector<StepEvent> events;
  double min_swing_z = 1e9, max_swing_z = -1e9;
  for (int i = 0; i < 500; ++i) {
    for (const auto& e : h.advance(0.01)) events.push_back(e);
    if (h.phase() == GaitPhase::Swing) {
      const Side s = h.swingTarget()->side;
      const double z = h.footPose(s).translation().z();
      max_swing_z = std::max(max_swing_z, z);
      min_swing_z = std::min(min_swing_z, z);
    }
  }
  const double ds = robot.gait.double_support_duration_s, sw = robot.gait.swing_duration_s;
  ASSERT_EQ(events.size(), 6u);
  for (int k = 0; k < 3; ++k) {
    const auto& lift = events[2 * k];
    const auto& touch = events[2 * k + 1];
    EXPECT_EQ(lift.type, StepEvent::Type::Liftoff);
    EXPECT_EQ(touch.type, StepEvent::Type::Touchdown);
    EXPECT_EQ(lift.side, plan[k].side);
    EXPECT_EQ(touch.step_index, k);
    EXPECT_NEAR(lift.time_s, ds + k * (ds + sw), 1e-9);
    EXPECT_NEAR(touch.time_s, (k + 1) * (ds + sw), 1e-9);
    EXPECT_TRUE(touch.safety.safe) << touch.safety.reason;
    EXPECT_NEAR(touch.target.position.x(), plan[k].position.x(), 1e-12);
  }
  EXPECT_NEAR(max_swing_z, robot.gait.swing_height_m, 1e-6);
  EXPECT_GE(min_swing_z, -1e-9);
  EXPECT_NEAR(h.foot(Side::Left).position.x(), 0.75, 1e-9);
  EXPECT_NEAR(h.foot(Side::Right).position.x(), 0.5, 1e-9);
  EXPECT_EQ(h.stepsTaken(), 3);
  EXPECT_EQ(h.phase(), GaitPhase::Standing);
  EXPECT_GT(h.standingTime(), 0.0);
  // The pelvis ended between the feet, the camera above and ahead of it, pitched down.
  const Eigen::Isometry3d P = h.pelvisPose(), C = h.cameraPose();
  EXPECT_NEAR(P.translation().x(), 0.625, 0.02);
  EXPECT_NEAR(C.translation().z(), sim.robot_model.camera_height_m, 1e-6);
  EXPECT_GT(C.translation().x(), P.translation().x());
  EXPECT_NEAR(radToDeg(std::asin(-(C.linear().col(2)).z())), sim.robot_model.camera_pitch_deg, 1e-6);
}

TEST_F(HumanoidTest, QueueReplacementKeepsTheStepInSwing) {
  auto [l, r] = Humanoid::standingFeet(world.staticScene(), {0, 0}, 0.0, robot);
  Humanoid h(robot, sim, world.staticScene(), l, r);
  Footstep a;
  a.side = Side::Left;
  a.position = {0.3, 0.13, 0.0};
  Footstep b = a;
  b.side = Side::Right;
  b.position = {0.55, -0.13, 0.0};
  h.setPlan({a, b});
  h.advance(robot.gait.double_support_duration_s + 0.3);  // in swing of step a
  ASSERT_EQ(h.phase(), GaitPhase::Swing);
  Footstep c = b;
  c.position = {0.45, -0.2, 0.0};
  h.setPlan({c});
  std::vector<StepEvent> events = h.advance(5.0);
  ASSERT_EQ(events.size(), 3u);  // touchdown a, liftoff c, touchdown c
  EXPECT_NEAR(events[0].target.position.x(), 0.3, 1e-12);
  EXPECT_NEAR(events[2].target.position.x(), 0.45, 1e-12);
  EXPECT_NEAR(h.foot(Side::Right).position.y(), -0.2, 1e-12);
}

TEST_F(HumanoidTest, SwingClearsABlockAndShakeFollowsImpact) {
  const World blocks(courseFromYaml("footfall_course: 1\nname: b\nboxes:\n  - {center: [0.3, -0.13, 0.15], size: [0.1, 0.3, 0.3]}\ngoal_x_m: 2\n",
                                    "b.yaml"));
  auto [l, r] = Humanoid::standingFeet(blocks.staticScene(), {0, 0}, 0.0, robot);
  Humanoid h(robot, sim, blocks.staticScene(), l, r);
  Footstep f;
  f.side = Side::Right;
  f.position = {0.6, -0.13, 0.0};
  h.setPlan({f});
  double max_z = 0;
  std::vector<double> pitch;
  for (int i = 0; i < 300; ++i) {
    h.advance(0.01);
    if (h.phase() == GaitPhase::Swing) {
      const Eigen::Isometry3d F = h.footPose(Side::Right);
      if (std::abs(F.translation().x() - 0.3) < 0.2) max_z = std::max(max_z, F.translation().z());
      if (std::abs(F.translation().x() - 0.3) < 0.05) {
        EXPECT_GT(F.translation().z(), 0.3);  // over the 0.3 m block
      }
    }
    pitch.push_back(std::asin(-h.cameraPose().linear().col(2).z()));
  }
  EXPECT_NEAR(max_z, 0.3 + robot.gait.swing_height_m, 1e-6);
  // Touchdown at 1.4 s: the head pitch oscillates right after and settles later.
  const double base = degToRad(sim.robot_model.camera_pitch_deg);
  double shake = 0, late = 0;
  for (int i = 140; i < 165; ++i) shake = std::max(shake, std::abs(pitch[static_cast<std::size_t>(i)] - base));
  for (int i = 250; i < 300; ++i) late = std::max(late, std::abs(pitch[static_cast<std::size_t>(i)] - base));
  EXPECT_GT(radToDeg(shake), 0.2);
  EXPECT_LT(radToDeg(late), 1e-6);
}

TEST(StateEstimator, DriftMatchesThePaperFigures) {
  SimEstimatorConfig config;
  double yaw_sum = 0, step_sum = 0;
  const int runs = 40;
  for (int seed = 1; seed <= runs; ++seed) {
    StateEstimator e(config, seed);
    Eigen::Vector3d last = Eigen::Vector3d::Zero();
    for (int k = 0; k < 25; ++k) {
      const Eigen::Isometry3d pelvis = poseFromXYYaw(0.2 * k, 0.0, 0.0, 0.9);
      const Eigen::Vector3d before = e.estimate(pelvis).translation() - pelvis.translation();
      e.onTouchdown(pelvis);
      const Eigen::Vector3d after = e.estimate(pelvis).translation() - pelvis.translation();
      step_sum += (after - before).head<2>().norm();
      last = after;
    }
    yaw_sum += radToDeg(yawOf(e.drift()));
  }
  EXPECT_NEAR(yaw_sum / runs, 1.0, 0.1);               // ~1 deg over 25 steps
  EXPECT_NEAR(step_sum / (runs * 25), 0.01, 0.0015);   // ~1 cm per step
}

TEST(Courses, EveryPresetLoadsRendersAndHasAReferencePath) {
  const auto dir = test::sourceRoot() / "configs" / "courses";
  const auto names = coursePresetNames(dir);
  for (const char* expected : {"uneven-gaps", "uniform-blocks", "drc-trials", "flat", "stairs", "stepping-stones", "random"})
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
  const RobotConfig robot;
  for (const auto& name : names) {
    SCOPED_TRACE(name);
    const Course c = loadCourse(name, dir, 1, 0.5, robot);
    const World world(c);
    const auto path = referenceFootstepPath(world, robot);
    ASSERT_TRUE(path) << "no ground-truth footstep path";
    for (const auto& s : *path) {
      const StepSafety safety = checkStepSafety(world.staticScene(), s, robot.foot, SimSafetyConfig{});
      EXPECT_TRUE(safety.safe) << safety.reason;
    }
    if (name == "uneven-gaps") {
      EXPECT_GE(path->size(), 25u);
      EXPECT_LE(path->size(), 40u);
    }
    Simulation sim(world, robot, smallConfig(64));
    const SimFrame f = sim.next();
    EXPECT_EQ(f.stereo.left.rows, 64);
    cv::Scalar mean, sd;
    cv::meanStdDev(f.stereo.left, mean, sd);
    EXPECT_GT(sd[0], 5.0);  // textured, not blank
    EXPECT_GT(cv::countNonZero(f.stereo.depth_gt == f.stereo.depth_gt), 64 * 64 / 2);
  }
}

TEST(Courses, YamlRoundTripAndErrorsNameTheFile) {
  const Course c = courseFromYaml(R"(
footfall_course: 1
name: rt
materials:
  shiny: {texture: brick, contrast: 0.3, color: [0.2, 0.3, 0.4], scale_m: 0.05}
boxes:
  - {center: [1, 2, 0.1], yaw_deg: 30, roll_deg: 5, pitch_deg: -7, material: shiny}
movers:
  - {kind: person, path: [[0, 1, 1, 0.9], [2, 2, 1, 0.9]], loop: true}
start: {xy: [0.5, 0.1], yaw_deg: 0}
goal_x_m: 4
)",
                                  "rt.yaml");
  const Course back = courseFromYaml(courseToYaml(c), "back.yaml");
  ASSERT_EQ(back.boxes.size(), 1u);
  EXPECT_TRUE(back.boxes[0].pose().isApprox(c.boxes[0].pose(), 1e-9));
  EXPECT_EQ(back.boxes[0].material, "shiny");
  EXPECT_EQ(back.material("shiny").texture, "brick");
  ASSERT_EQ(back.movers.size(), 1u);
  EXPECT_TRUE(back.movers[0].loop);
  EXPECT_TRUE(back.movers[0].positionAt(3.0).isApprox(Eigen::Vector3d(1.5, 1, 0.9)));
  EXPECT_EQ(back.start_xy, c.start_xy);

  auto message = [](const std::string& yaml) {
    try {
      courseFromYaml(yaml, "bad.yaml");
    } catch (const Error& e) {
      EXPECT_EQ(e.category(), ErrorCategory::Input);
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("footfall_course: 1\nboxes: [ {center: [1, 2]").find("bad.yaml:"), std::string::npos);
  EXPECT_NE(message("footfall_course: 1\nboxes:\n  - {center: [1, 2]}\n").find("bad.yaml:3"), std::string::npos);
  EXPECT_NE(message("footfall_course: 1\nboxez: []\n").find("unknown key 'boxez'"), std::string::npos);
  EXPECT_NE(message("footfall_course: 1\nboxes:\n  - {center: [1, 2, 3], material: lava}\n").find("lava"), std::string::npos);
  EXPECT_NE(message("name: x\n").find("footfall_course"), std::string::npos);
  EXPECT_NE(message("footfall_course: 1\nmeshes:\n  - {file: /nonexistent/terrain.ply}\n").find("/nonexistent/terrain.ply"), std::string::npos);
}

TEST(Courses, MalformedMeshesGiveOneLineErrors) {
  const auto dir = test::tempDir("sim-badmesh");
  std::ofstream(dir / "trunc.ply") << "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\nabc";
  std::ofstream(dir / "ascii.ply") << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                                      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  std::ofstream(dir / "badidx.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n";
  std::ofstream(dir / "quad.obj") << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
  std::ofstream(dir / "notply.ply") << "hello\n";
  for (const char* f : {"trunc.ply", "badidx.obj", "notply.ply"}) {
    try {
      readMesh(dir / f);
      ADD_FAILURE() << f << " was accepted";
    } catch (const Error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(f), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
  }
  EXPECT_EQ(readMesh(dir / "ascii.ply").triangles.size(), 1u);
  EXPECT_EQ(readMesh(dir / "quad.obj").triangles.size(), 2u);
  std::filesystem::remove_all(dir);
}

TEST(Simulation, WalkingFrameShowsLegsAndStereoSequenceRoundTrips) {
  const World world(courseFromYaml("footfall_course: 1\nname: flat\ngoal_x_m: 3\n", "flat.yaml"));
  const RobotConfig robot;
  SimConfig config = smallConfig(96);
  Simulation sim(world, robot, config);
  Footstep f;
  f.side = Side::Left;
  f.position = {0.3, 0.13, 0.0};
  sim.humanoid().setPlan({f});
  const auto dir = test::tempDir("sim-seq");
  io::StereoSequenceInfo info;
  info.rig = sim.renderer().rig();
  info.frame_rate_hz = config.camera.rate_hz;
  info.course = "flat";
  info.has_depth_gt = info.has_self_mask = true;
  io::StereoSequenceWriter writer(dir / "seq", info);
  std::vector<SimFrame> frames;
  for (int i = 0; i < 20; ++i) {
    frames.push_back(sim.next());
    const SimFrame& s = frames.back();
    io::StereoSequenceFrame out;
    out.timestamp_s = s.time_s;
    out.left = s.stereo.left;
    out.right = s.stereo.right;
    out.depth_gt_m = s.stereo.depth_gt;
    out.self_mask = s.stereo.self_mask;
    out.T_world_left_gt = s.stereo.T_world_left;
    out.T_world_left_estimate = s.T_world_left_estimate;
    writer.write(out);
  }
  writer.finish();
  EXPECT_EQ(sim.touchdowns().size(), 1u);
  EXPECT_GT(cv::countNonZero(frames[0].stereo.self_mask), 20);  // the feet are in view
  // After the touchdown the estimate has drifted away from the truth.
  EXPECT_GT(translationDistance(frames.back().T_world_left_estimate, frames.back().stereo.T_world_left), 1e-4);

  const io::StereoSequenceInfo back = io::readStereoSequenceInfo(dir / "seq");
  EXPECT_EQ(back.frames, 20);
  EXPECT_EQ(back.course, "flat");
  EXPECT_NEAR(back.rig.left.fx, info.rig.left.fx, 1e-9);
  EXPECT_NEAR(back.rig.baseline_m, 0.07, 1e-12);
  const io::StereoSequenceFrame f7 = io::readStereoSequenceFrame(dir / "seq", back, 7);
  EXPECT_EQ(cv::norm(f7.left, frames[7].stereo.left, cv::NORM_INF), 0.0);
  EXPECT_NEAR(f7.timestamp_s, 0.7, 1e-6);
  EXPECT_LT(translationDistance(f7.T_world_left_gt, frames[7].stereo.T_world_left), 1e-8);
  const float z = frames[7].stereo.depth_gt.at<float>(90, 48);
  EXPECT_NEAR(f7.depth_gt_m.at<float>(90, 48), z, 0.0006);
  // Refuses to write into a folder that is not a sequence.
  std::ofstream(dir / "other.txt") << "x";
  EXPECT_THROW(io::StereoSequenceWriter(dir, info), Error);
  std::filesystem::remove_all(dir);
}

TEST(Render, OverviewSeesTheWholeCourse) {
  const World world(blocksCourse());
  const double hfov = 70.0, vfov = 50.0;
  const Eigen::Isometry3d T_world_camera = overviewCameraPose(world.course(), hfov, vfov);
  const double tx = std::tan(degToRad(hfov) / 2), ty = std::tan(degToRad(vfov) / 2);
  for (const Box& b : world.course().boxes)
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d corner = b.center + 0.5 * Eigen::Vector3d((k & 1 ? 1 : -1) * b.size.x(), (k & 2 ? 1 : -1) * b.size.y(),
                                                                       (k & 4 ? 1 : -1) * b.size.z());
      const Eigen::Vector3d p = T_world_camera.inverse() * corner;  // rotations ignored: the boxes are small
      ASSERT_GT(p.z(), 0.5);
      EXPECT_LT(std::abs(p.x() / p.z()), tx);
      EXPECT_LT(std::abs(p.y() / p.z()), ty);
    }
  // The picture shows the blocks: brighter sunlit tops and darker sides make real contrast.
  const cv::Mat image = renderOverview(world, smallConfig(), 160, 100);
  ASSERT_EQ(image.cols, 160);
  ASSERT_EQ(image.rows, 100);
  cv::Scalar mean, stddev;
  cv::meanStdDev(image, mean, stddev);
  EXPECT_GT(stddev[0], 10.0);
  EXPECT_THROW(renderOverview(world, smallConfig(), 4, 100), Error);
}

TEST(Cli, SimPreviewRefusesToOverwrite) {
  const auto dir = test::tempDir("sim-preview");
  const std::string out = (dir / "stairs.png").string();
  auto r = test::runCli("sim preview --course stairs --width 64 --height 40 --out \"" + out + "\"");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(cv::imread(out, cv::IMREAD_UNCHANGED).cols, 64);
  r = test::runCli("sim preview --course stairs --width 64 --height 40 --out \"" + out + "\"");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--force"), std::string::npos) << r.err;
  r = test::runCli("sim preview --course stairs --out \"" + (dir / "x.jpg").string() + "\"");
  EXPECT_EQ(r.exit_code, 2);
  std::filesystem::remove_all(dir);
}

TEST(Cli, SimHeightmapAndBadCourse) {
  const auto dir = test::tempDir("sim-cli");
  auto r = test::runCli("sim heightmap --course stairs --resolution 0.05 --out \"" + (dir / "hm").string() + "\"");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "hm" / "heightmap.yaml"));
  EXPECT_TRUE(std::filesystem::exists(dir / "hm" / "mesh.ply"));
  EXPECT_TRUE(std::filesystem::exists(dir / "hm" / "course.yaml"));
  std::ofstream(dir / "bad.yaml") << "footfall_course: 1\nboxes:\n  - {centre: [1, 2, 3]}\n";
  r = test::runCli("sim heightmap --course \"" + (dir / "bad.yaml").string() + "\" --out \"" + (dir / "x").string() + "\"");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.yaml:3"), std::string::npos) << r.err;
  EXPECT_EQ(test::countLines(r.err), 1) << r.err;
  r = test::runCli("sim render --course nowhere --frames 1 --out \"" + (dir / "y").string() + "\"");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("uneven-gaps"), std::string::npos) << r.err;  // lists the presets
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace footfall::sim
