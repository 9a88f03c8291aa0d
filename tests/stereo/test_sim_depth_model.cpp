// The depth error model sigma_z = z^2 sigma_d / (f B) against the simulator's rendered stereo
// pairs (Embree renderer with the sensor noise model): empirical depth error per range bin of
// the full pipeline (SGBM + speckle filter) within a factor 1.5 of the model.

#include <cmath>

#include <gtest/gtest.h>

#include "footfall/core/angles.hpp"
#include "footfall/sim/course.hpp"
#include "footfall/sim/render.hpp"
#include "footfall/sim/world.hpp"
#include "footfall/stereo/depth.hpp"
#include "footfall/stereo/evaluation.hpp"

using namespace footfall;

TEST(SimDepthModel, EmpiricalErrorPerRangeBinWithinFactor1p5OfModel) {
  const sim::World world(sim::courseFromYaml(R"(
footfall_course: 1
name: blocks
boxes:
  - {center: [1.4, 0.2, 0.075]}
  - {center: [1.5, -0.3, 0.2], pitch_deg: 15}
  - {center: [2.0, 0.0, 0.15], size: [0.4, 0.6, 0.3]}
goal_x_m: 3
)",
                                             "blocks.yaml"));
  sim::SimConfig config;
  config.camera.width_px = config.camera.height_px = 320;
  config.camera.samples_per_pixel = 4;
  const sim::StereoRenderer renderer(world, config);
  const StereoRig& rig = renderer.rig();
  stereo::StereoConfig cfg;
  cfg.max_depth_m = 6.0;
  stereo::StereoPipeline pipeline(cfg, stereo::StereoCalibration::fromRig(rig));
  cv::Mat depth_all(0, 320, CV_32F), truth_all(0, 320, CV_32F);
  int frame = 0;
  for (const double pitch_deg : {30.0, 45.0, 60.0}) {
    const sim::StereoFrame f = renderer.render(world.staticScene(), sim::cameraPoseLooking({0.2, 0.0, 1.5}, 0.0, degToRad(pitch_deg)), frame++);
    const auto r = pipeline.process(f.left, f.right);
    // Ground truth only away from depth discontinuities (mixed pixels) and the unmatched border.
    cv::Mat truth = f.depth_gt.clone();
    for (int v = 0; v < truth.rows; ++v)
      for (int u = 0; u < truth.cols; ++u) {
        const float z = f.depth_gt.at<float>(v, u);
        bool edge = u < cfg.num_disparities_px + 4 || u < 3 || u >= truth.cols - 3 || v < 3 || v >= truth.rows - 3;
        for (int k = -3; !edge && k <= 3; k += 6)
          edge = std::abs(f.depth_gt.at<float>(v, u + k) - z) > 0.03f * z || std::abs(f.depth_gt.at<float>(v + k, u) - z) > 0.03f * z;
        if (edge) truth.at<float>(v, u) = std::numeric_limits<float>::quiet_NaN();
      }
    depth_all.push_back(r.depth.depth_m);
    truth_all.push_back(truth);
  }
  std::int64_t outliers = 0;
  const auto bins = stereo::depthErrorByRange(depth_all, truth_all, rig, cfg.disparity_sigma_px, {1.0, 1.5, 2.0, 2.7, 3.5}, 5.0, &outliers);
  std::int64_t used = 0;
  for (const auto& b : bins) {
    SCOPED_TRACE(::testing::Message() << b.z_min_m << "-" << b.z_max_m << " m: n " << b.count << " rms " << b.rms_error_m << " model "
                                      << b.model_sigma_m << " ratio " << b.ratio());
    used += b.count;
    if (b.count < 2000) continue;  // too few pixels at this range in these views
    EXPECT_GT(b.ratio(), 1.0 / 1.5);
    EXPECT_LT(b.ratio(), 1.5);
  }
  EXPECT_GT(used, 30000);
  EXPECT_LT(static_cast<double>(outliers), 0.05 * static_cast<double>(used + outliers));
}
