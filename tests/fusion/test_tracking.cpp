#include <atomic>
#include <chrono>
#include <cmath>
#include <random>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "footfall/core/pose.hpp"
#include "footfall/fusion/pipeline.hpp"
#include "fusion/synthetic_scene.hpp"

namespace footfall::fusion {
namespace {

using test::Box;
using test::lookingDown;
using test::renderDepth;
using test::renderIntensity;
using test::SyntheticScene;

SyntheticScene blocksScene() {
  SyntheticScene s;
  s.boxes.push_back({{0.2, -0.5, 0.0}, {0.6, -0.1, 0.15}});
  s.boxes.push_back({{0.3, 0.1, 0.0}, {0.7, 0.5, 0.3}});
  s.boxes.push_back({{0.9, -0.3, 0.0}, {1.2, 0.2, 0.22}});
  s.boxes.push_back({{-0.2, 0.5, 0.0}, {0.1, 0.8, 0.4}});
  return s;
}

/// The blocks plus two walls: depth-only ICP needs vertical structure to fix x, y and yaw
/// (over bare terrain it needs the prior, see FusedTracking... and the photometric test).
SyntheticScene blocksWithWalls() {
  SyntheticScene s = blocksScene();
  s.boxes.push_back({{1.6, -1.5, 0.0}, {1.8, 1.5, 1.0}});
  s.boxes.push_back({{-1.0, 1.1, 0.0}, {1.8, 1.3, 0.8}});
  return s;
}

FusionConfig trackingConfig(const std::string& mode) {
  FusionConfig c;
  c.voxel_size_m = 0.02;
  c.volume_size_m = {3.2, 3.2, 1.28};
  c.truncation_m = 0.06;
  c.min_observations = 3;
  c.window_ahead_m = 1.2;
  c.tracking.mode = mode;
  c.tracking.image_scale = 1.0;
  return c;
}

PinholeCamera camera() { return PinholeCamera::fromFov(160, 120, 80.0 * M_PI / 180, 65.0 * M_PI / 180); }

Eigen::Isometry3d truePose(int i) {
  return lookingDown({-0.9 + 0.012 * i, 0.15 * std::sin(0.05 * i), 1.3 + 0.05 * std::sin(0.07 * i)}, 0.1 * std::sin(0.04 * i),
                     0.8 + 0.05 * std::cos(0.06 * i));
}

struct SequenceRun {
  double ate_rmse = 0, prior_ate_rmse = 0;
  int tracked = 0, fallback = 0;
};

/// Runs the pipeline over `n` frames; the prior (when given) drifts `drift_per_frame` in x and
/// 0.05 deg of yaw per frame.
SequenceRun runSequence(FusionConfig cfg, int n, bool with_prior, double drift_per_frame, bool texture, const SyntheticScene& scene) {
  FusionPipeline pipe(cfg);
  const PinholeCamera cam = camera();
  SequenceRun run;
  Eigen::Isometry3d drift = Eigen::Isometry3d::Identity();
  double se = 0, se_prior = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Isometry3d T = truePose(i);
    const auto depth = renderDepth(scene, cam, T);
    const auto intensity = renderIntensity(scene, cam, T);
    FusionFrame f = test::makeFrame(cam, depth, 0.005);
    if (texture) f.intensity = {intensity.data(), cam.width, cam.height, 0};
    f.timestamp_s = i / 15.0;
    const Eigen::Isometry3d prior = drift * T;
    if (with_prior) f.T_world_camera_prior = prior;
    if (i == 0) pipe.setInitialPose(T);
    const FrameResult r = pipe.process(f);
    if (i > 0) {
      run.tracked += r.tracking.status == TrackingStatus::Tracked;
      run.fallback += r.tracking.status == TrackingStatus::Fallback;
    }
    se += std::pow(translationDistance(r.tracking.T_world_camera, T), 2);
    se_prior += std::pow(translationDistance(prior, T), 2);
    drift = poseFromXYZRPY(drift_per_frame, 0, 0, 0, 0, 0.05 * M_PI / 180) * drift;
  }
  run.ate_rmse = std::sqrt(se / n);
  run.prior_ate_rmse = std::sqrt(se_prior / n);
  return run;
}

TEST(Tracking, VisualTrackingFollowsTheCameraOverBlocks) {
  const SequenceRun run = runSequence(trackingConfig("visual"), 40, false, 0.0, false, blocksWithWalls());
  EXPECT_GE(run.tracked, 38);
  EXPECT_LT(run.ate_rmse, 0.006);
}

TEST(Tracking, FusedTrackingDriftsLessThanTheStateEstimate) {
  const SequenceRun run = runSequence(trackingConfig("fused"), 40, true, 0.003, false, blocksScene());
  EXPECT_GT(run.prior_ate_rmse, 0.05);
  EXPECT_LT(run.ate_rmse, 0.25 * run.prior_ate_rmse);
  EXPECT_GE(run.tracked, 35);
}

TEST(Tracking, KinematicModeUsesThePriorMotion) {
  const SequenceRun run = runSequence(trackingConfig("kinematic"), 20, true, 0.003, false, blocksScene());
  EXPECT_EQ(run.tracked, 0);
  // Relative to the first frame the kinematic pose drifts with the prior (the first pose is exact).
  EXPECT_GT(run.ate_rmse, 0.02);
}

TEST(Tracking, PhotometricTermConstrainsAFlatTexturedFloor) {
  // A plane alone leaves x, y and yaw free for point-to-plane ICP; the texture pins them down.
  SyntheticScene floor;
  FusionConfig depth_only = trackingConfig("visual");
  depth_only.tracking.photometric_weight = 0.0;
  const SequenceRun without = runSequence(depth_only, 30, false, 0.0, true, floor);
  EXPECT_GT(without.fallback, 20) << "a bare plane must trip the conditioning gate";
  FusionConfig with_photo = trackingConfig("visual");
  with_photo.tracking.photometric_weight = 1.0;
  with_photo.tracking.min_condition = 0.0;
  const SequenceRun with = runSequence(with_photo, 30, false, 0.0, true, floor);
  EXPECT_GE(with.tracked, 27);
  EXPECT_LT(with.ate_rmse, 0.015);
}

/// Visual tracking over the walled blocks with depth noise growing with z^2 (a structured-light
/// sensor's), the per-pixel sigma handed to the pipeline; ATE RMSE over the sequence.
double ateWithKinectLikeNoise(FusionConfig cfg) {
  FusionPipeline pipe(cfg);
  const PinholeCamera cam = camera();
  const SyntheticScene scene = blocksWithWalls();
  std::mt19937 rng(7);
  std::normal_distribution<float> unit(0.0f, 1.0f);
  double se = 0;
  const int n = 30;
  for (int i = 0; i < n; ++i) {
    const Eigen::Isometry3d T = truePose(i);
    std::vector<float> depth = renderDepth(scene, cam, T), sigma(depth.size(), NAN);
    for (std::size_t k = 0; k < depth.size(); ++k) {
      if (!(depth[k] > 0)) continue;
      const float dz = depth[k] - 0.5f;
      sigma[k] = 0.001f + 0.006f * dz * dz;
      depth[k] += sigma[k] * unit(rng);
    }
    FusionFrame f = test::makeFrame(cam, depth);
    f.sigma_m = {sigma.data(), cam.width, cam.height, 0};
    f.timestamp_s = i / 15.0;
    if (i == 0) pipe.setInitialPose(T);
    se += std::pow(translationDistance(pipe.process(f).tracking.T_world_camera, T), 2);
  }
  return std::sqrt(se / n);
}

TEST(Tracking, DepthSigmaWeightingDiscountsNoisyFarPoints) {
  FusionConfig uniform = trackingConfig("visual");
  FusionConfig weighted = uniform;
  weighted.tracking.icp_depth_sigma_weighting = true;
  weighted.tracking.icp_sigma_m = 0.001;
  const double ate_uniform = ateWithKinectLikeNoise(uniform), ate_weighted = ateWithKinectLikeNoise(weighted);
  std::printf("ATE RMSE uniform %.2f mm, sigma-weighted %.2f mm\n", 1e3 * ate_uniform, 1e3 * ate_weighted);
  EXPECT_LT(ate_weighted, 0.8 * ate_uniform);
}

TEST(Tracking, APixelWithoutAUsableSigmaTakesTheFramesDefault) {
  // Weighted ICP with a sigma image of NaN, zero and negative values tracks exactly as with no
  // sigma image (every pixel at default_sigma_m), as integration treats them.
  FusionConfig cfg = trackingConfig("visual");
  cfg.tracking.icp_depth_sigma_weighting = true;
  const PinholeCamera cam = camera();
  auto run = [&](bool bad_sigma_image) {
    FusionPipeline pipe(cfg);
    std::vector<Eigen::Matrix4d> poses;
    for (int i = 0; i < 8; ++i) {
      const auto depth = renderDepth(blocksWithWalls(), cam, truePose(i));
      std::vector<float> sigma(depth.size());
      for (std::size_t k = 0; k < sigma.size(); ++k) sigma[k] = k % 3 == 0 ? NAN : k % 3 == 1 ? 0.0f : -1.0f;
      FusionFrame f = test::makeFrame(cam, depth, 0.005);
      if (bad_sigma_image) f.sigma_m = {sigma.data(), cam.width, cam.height, 0};
      f.timestamp_s = i / 15.0;
      if (i == 0) pipe.setInitialPose(truePose(0));
      poses.push_back(pipe.process(f).tracking.T_world_camera.matrix());
    }
    return poses;
  };
  const auto with_default = run(false), with_bad = run(true);
  for (std::size_t i = 0; i < with_default.size(); ++i) EXPECT_TRUE(with_bad[i] == with_default[i]) << "frame " << i;
}

TEST(Tracking, TwoThreadsGiveTheSamePosesOnEveryRun) {
  // The walking loop's simulated clock promises identical walks for one seed: the tracker's
  // sums over the image must not depend on which worker took which rows.
  FusionConfig cfg = trackingConfig("fused");
  cfg.threads = 2;
  const PinholeCamera cam = camera();
  const SyntheticScene scene = blocksScene();
  auto run = [&] {
    FusionPipeline pipe(cfg);
    std::vector<Eigen::Matrix4d> poses;
    Eigen::Isometry3d drift = Eigen::Isometry3d::Identity();
    for (int i = 0; i < 12; ++i) {
      const auto depth = renderDepth(scene, cam, truePose(i));
      FusionFrame f = test::makeFrame(cam, depth);
      f.timestamp_s = i / 15.0;
      f.T_world_camera_prior = drift * truePose(i);
      if (i == 0) pipe.setInitialPose(truePose(0));
      poses.push_back(pipe.process(f).tracking.T_world_camera.matrix());
      drift = poseFromXYZRPY(0.003, 0, 0, 0, 0, 0.05 * M_PI / 180) * drift;
    }
    return poses;
  };
  const auto first = run();
  for (int repeat = 0; repeat < 3; ++repeat) {
    const auto again = run();
    ASSERT_EQ(again.size(), first.size());
    for (std::size_t i = 0; i < first.size(); ++i) EXPECT_TRUE(again[i] == first[i]) << "frame " << i << ", repeat " << repeat;
  }
}

TEST(Tracking, PoseJumpFallsBackToThePrediction) {
  FusionConfig cfg = trackingConfig("visual");
  FusionPipeline pipe(cfg);
  const PinholeCamera cam = camera();
  const SyntheticScene scene = blocksWithWalls();
  for (int i = 0; i < 6; ++i) {
    const auto depth = renderDepth(scene, cam, truePose(0));
    if (i == 0) pipe.setInitialPose(truePose(0));
    pipe.process(test::makeFrame(cam, depth));
  }
  // The camera teleports 0.6 m sideways: ICP cannot explain it within the gates.
  Eigen::Isometry3d far = truePose(0);
  far.translation().y() += 0.6;
  const auto depth = renderDepth(scene, cam, far);
  const Eigen::Isometry3d before = pipe.cameraPose();
  EXPECT_LT(translationDistance(before, truePose(0)), 0.01);
  const FrameResult r = pipe.process(test::makeFrame(cam, depth));
  EXPECT_EQ(r.tracking.status, TrackingStatus::Fallback);
  EXPECT_FALSE(r.tracking.failure.empty());
  EXPECT_LT(translationDistance(r.tracking.T_world_camera, before), 1e-9);  // no prior: constant position
}

/// A model fused (at the true pose, 6 frames) from only the left `kept_columns` of the view,
/// then the full view tracked against it, with the true pose as prior.
FrameResult trackFullViewAgainstPartOfIt(int kept_columns) {
  FusionPipeline pipe(trackingConfig("fused"));
  const PinholeCamera cam = camera();
  const Eigen::Isometry3d T0 = truePose(0);
  const std::vector<float> full = renderDepth(blocksWithWalls(), cam, T0);
  std::vector<float> part = full;
  for (int v = 0; v < cam.height; ++v)
    for (int u = kept_columns; u < cam.width; ++u) part[static_cast<std::size_t>(v) * cam.width + u] = NAN;
  pipe.setInitialPose(T0);
  for (int i = 0; i < 6; ++i) {
    FusionFrame f = test::makeFrame(cam, part);
    f.T_world_camera_prior = T0;
    f.timestamp_s = i / 15.0;
    pipe.process(f);
  }
  FusionFrame f = test::makeFrame(cam, full);
  f.T_world_camera_prior = T0;
  f.timestamp_s = 0.4;
  return pipe.process(f);
}

TEST(Tracking, GroundTheModelHasNotSeenYetIsNoTrackingFailure) {
  // Walking forward, the camera keeps seeing ground the model does not hold yet (or not in
  // enough frames): points that land on no model surface neither confirm nor contradict the
  // pose. Here the model holds only what the left half of the view saw (about a fifth of the
  // full frame's points land on it, below the inlier-fraction gate if counted over all points).
  const FrameResult r = trackFullViewAgainstPartOfIt(camera().width / 2);
  EXPECT_EQ(r.tracking.status, TrackingStatus::Tracked) << r.tracking.failure;
  EXPECT_LT(r.tracking.model_overlap_fraction, 0.25);
  EXPECT_GT(r.tracking.inlier_fraction, 0.8);
  EXPECT_LT(translationDistance(r.tracking.T_world_camera, truePose(0)), 0.01);
}

TEST(Tracking, TooLittleOfTheViewOnTheModelFallsBack) {
  // A model of the left tenth of the view: too few of the points land on it to trust a pose.
  const FrameResult r = trackFullViewAgainstPartOfIt(camera().width / 10);
  EXPECT_LT(r.tracking.model_overlap_fraction, 0.05);
  EXPECT_EQ(r.tracking.status, TrackingStatus::Fallback);
  EXPECT_EQ(trackingGateName(r.tracking.failure), "model overlap") << r.tracking.failure;
}

TEST(Pipeline, SkipsEmptyFramesAndPriorJumps) {
  FusionConfig cfg = trackingConfig("fused");
  FusionPipeline pipe(cfg);
  const PinholeCamera cam = camera();
  const SyntheticScene scene = blocksScene();
  for (int i = 0; i < 5; ++i) {
    const auto depth = renderDepth(scene, cam, truePose(i));
    FusionFrame f = test::makeFrame(cam, depth);
    f.T_world_camera_prior = truePose(i);
    pipe.process(f);
  }
  const std::int64_t observed = pipe.volume().countObserved();
  std::vector<float> nan_depth(std::size_t(cam.width) * cam.height, NAN);
  FusionFrame empty = test::makeFrame(cam, nan_depth);
  empty.T_world_camera_prior = truePose(5);
  const FrameResult r = pipe.process(empty);
  EXPECT_FALSE(r.integrated);
  EXPECT_NE(r.skip_reason.find("valid depth"), std::string::npos);
  EXPECT_EQ(pipe.volume().countObserved(), observed);
  // A prior that jumps 2 m in one frame is not integrated either.
  const auto depth = renderDepth(scene, cam, truePose(6));
  FusionFrame jump = test::makeFrame(cam, depth);
  Eigen::Isometry3d jumped = truePose(6);
  jumped.translation().x() += 2.0;
  jump.T_world_camera_prior = jumped;
  const FrameResult rj = pipe.process(jump);
  EXPECT_FALSE(rj.integrated);
  EXPECT_EQ(pipe.volume().countObserved(), observed);
  // The heightmap is delivered in the humanoid frame (a prior was seen).
  EXPECT_EQ(pipe.heightmap().frame, "humanoid");
}

// The walking loop's use: frames processed on one thread while another takes heightmaps, and
// the window centred by the caller's rule. The map must come out as a sequential run makes it.
TEST(Pipeline, HeightmapsWhileProcessingAndACallerChosenWindow) {
  const FusionConfig cfg = trackingConfig("fused");
  const PinholeCamera cam = camera();
  const SyntheticScene scene = blocksScene();
  const int n = 8;
  std::vector<std::vector<float>> depths;
  for (int i = 0; i < n; ++i) depths.push_back(renderDepth(scene, cam, truePose(i)));
  auto below = [](const Eigen::Isometry3d& T) { return Eigen::Vector3d(T.translation() + Eigen::Vector3d(0.5, 0.0, -1.0)); };
  auto run = [&](FusionPipeline& pipe) {
    for (int i = 0; i < n; ++i) {
      FusionFrame f = test::makeFrame(cam, depths[static_cast<std::size_t>(i)]);
      f.T_world_camera_prior = truePose(i);
      pipe.process(f);
    }
  };
  FusionPipeline sequential(cfg);
  sequential.setWindowTarget(below);
  EXPECT_FALSE(sequential.hasMap());
  run(sequential);
  ASSERT_TRUE(sequential.hasMap());
  // Window centre: the target of the last move, within the recentring distance and a block.
  const Eigen::Vector3d target = below(sequential.cameraPose());
  EXPECT_LT((sequential.volume().centre() - target).norm(), cfg.window_recenter_m + 8 * cfg.voxel_size_m * std::sqrt(3.0));

  FusionPipeline concurrent(cfg);
  concurrent.setWindowTarget(below);
  std::atomic<bool> done{false};
  int reads = 0;
  std::thread reader([&] {
    while (!done.load()) {
      if (!concurrent.hasMap()) continue;
      const GridGeometry g = concurrent.heightmapFootprint(0.02);
      const Heightmap map = concurrent.heightmap(g);
      EXPECT_EQ(map.geometry.rows, g.rows);
      ++reads;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  run(concurrent);
  done = true;
  reader.join();
  EXPECT_GT(reads, 0);
  const Heightmap a = sequential.heightmap(), b = concurrent.heightmap();
  ASSERT_EQ(a.geometry.rows, b.geometry.rows);
  ASSERT_EQ(a.geometry.cols, b.geometry.cols);
  int known = 0;
  for (int r = 0; r < a.geometry.rows; ++r)
    for (int c = 0; c < a.geometry.cols; ++c) {
      ASSERT_EQ(std::isfinite(a.height(r, c)), std::isfinite(b.height(r, c)));
      if (!std::isfinite(a.height(r, c))) continue;
      ++known;
      EXPECT_NEAR(a.height(r, c), b.height(r, c), 1e-6);  // threads split sums differently
    }
  EXPECT_GT(known, 1000);
}

TEST(Tracking, GateNamesCountFailuresByGate) {
  EXPECT_EQ(trackingGateName("residual 0.0412 m > 0.0300 m"), "residual");
  EXPECT_EQ(trackingGateName("inlier fraction 0.12 < 0.25"), "inlier fraction");
  EXPECT_EQ(trackingGateName("ill-conditioned (eigenvalue ratio 1.00e-07)"), "ill-conditioned");
  EXPECT_EQ(trackingGateName("pose jump 0.200 m / 1.00 deg from the prediction"), "pose jump");
  EXPECT_EQ(trackingGateName("no model to track against"), "no model to track against");
  EXPECT_EQ(trackingGateName(""), "");
}

}  // namespace
}  // namespace footfall::fusion
