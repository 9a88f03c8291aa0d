#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "footfall/core/error.hpp"
#include "footfall/stereo/benchmark.hpp"
#include "footfall/stereo/depth.hpp"
#include "footfall/stereo/evaluation.hpp"
#include "footfall/stereo/matcher.hpp"
#include "footfall/stereo/speckle.hpp"

using namespace footfall;
using namespace footfall::stereo;

namespace {
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

StereoRig testRig(int w, int h) {
  StereoRig rig;
  rig.left = PinholeCamera::fromFov(w, h, 80.0 * M_PI / 180.0, 80.0 * M_PI / 180.0);
  rig.baseline_m = 0.07;
  return rig;
}
}  // namespace

TEST(Speckle, RemovesExactlyThePlantedSpeckles) {
  // A smooth slanted surface (large component) with planted speckles: small patches whose
  // disparity jumps away from the surface, some touching each other, some at the border, and
  // one patch exactly at the threshold that must stay.
  cv::Mat d(120, 160, CV_32F);
  for (int r = 0; r < d.rows; ++r)
    for (int c = 0; c < d.cols; ++c) d.at<float>(r, c) = 20.0f + 0.05f * static_cast<float>(c) + 0.03f * static_cast<float>(r);
  d(cv::Rect(0, 100, 160, 2)).setTo(kNaN);  // an invalid band splits off a 18-row strip (large)
  cv::Mat planted(d.size(), CV_8U, cv::Scalar(0));
  auto plant = [&](cv::Rect box, float value, bool expect_removed) {
    d(box).setTo(value);
    if (expect_removed) planted(box).setTo(255);
  };
  constexpr int kMinArea = 50;
  plant({10, 10, 5, 5}, 60.0f, true);    // 25 px
  plant({15, 10, 4, 4}, 62.0f, true);    // touches the previous one but differs by 2 px: separate
  plant({0, 40, 3, 7}, 5.0f, true);      // at the image border
  plant({100, 30, 7, 7}, 45.0f, true);   // 49 px: just below the threshold
  plant({60, 60, 10, 5}, 80.0f, false);  // 50 px: exactly the threshold, kept
  plant({130, 80, 1, 1}, 3.0f, true);    // a single pixel
  cv::Mat before = d.clone();
  const SpeckleStats s = removeSpeckles(d, kMinArea, 1.0);
  EXPECT_EQ(s.removed_components, 5);
  EXPECT_EQ(s.removed_pixels, 25 + 16 + 21 + 49 + 1);
  for (int r = 0; r < d.rows; ++r)
    for (int c = 0; c < d.cols; ++c) {
      const bool was_valid = !std::isnan(before.at<float>(r, c));
      if (planted.at<std::uint8_t>(r, c)) {
        EXPECT_TRUE(std::isnan(d.at<float>(r, c))) << r << "," << c;
      } else if (was_valid) {
        ASSERT_EQ(d.at<float>(r, c), before.at<float>(r, c)) << r << "," << c;
      }
    }
  EXPECT_EQ(s.valid_after, s.valid_before - s.removed_pixels);
}

TEST(Speckle, AgreesWithOpenCvFilterSpeckles) {
  // Same rule as cv::filterSpeckles (4-connectivity, |d1 - d2| <= max_diff) on a noisy SGBM output.
  const SyntheticPair p = makeSyntheticPair(256, 192, 48, 7);
  StereoConfig cfg;
  cfg.num_disparities_px = 48;
  cfg.uniqueness_ratio_pct = 0;
  cfg.disp12_max_diff_px = -1;
  cv::Mat d = makeMatcher(cfg)->compute(p.left, p.right);
  // Salt the result with random speckles so that there is something to remove.
  std::mt19937 rng(1);
  for (int i = 0; i < 400; ++i) d.at<float>(static_cast<int>(rng() % 192), static_cast<int>(rng() % 256)) = static_cast<float>(1 + rng() % 40);
  cv::Mat fixed(d.size(), CV_16S);
  for (int r = 0; r < d.rows; ++r)
    for (int c = 0; c < d.cols; ++c)
      fixed.at<short>(r, c) = std::isnan(d.at<float>(r, c)) ? short(-16) : static_cast<short>(std::lround(16 * d.at<float>(r, c)));
  cv::filterSpeckles(fixed, -16, 30, 16);
  const SpeckleStats s = removeSpeckles(d, 30, 1.0);
  EXPECT_GT(s.removed_components, 300);
  int disagree = 0;
  for (int r = 0; r < d.rows; ++r)
    for (int c = 0; c < d.cols; ++c) disagree += std::isnan(d.at<float>(r, c)) != (fixed.at<short>(r, c) == -16);
  EXPECT_EQ(disagree, 0);
}

TEST(Speckle, DefaultThresholdScalesWithImageArea) {
  StereoConfig cfg;
  EXPECT_EQ(cfg.speckleMinAreaPx(1024, 1024), static_cast<int>(std::lround(0.002 * 1024 * 1024)));  // ~2100 px at 1 MP
  EXPECT_NEAR(cfg.speckleMinAreaPx(512, 512) * 4, cfg.speckleMinAreaPx(1024, 1024), 4);
  cfg.speckle_min_area_px = 300;
  EXPECT_EQ(cfg.speckleMinAreaPx(1024, 1024), 300);
  cv::Mat d(4, 4, CV_32F, cv::Scalar(1));
  EXPECT_THROW(removeSpeckles(d, 0, 1.0), Error);
  cv::Mat wrong(4, 4, CV_16S);
  EXPECT_THROW(removeSpeckles(wrong, 10, 1.0), Error);
}

TEST(Matcher, EveryBackendRecoversSyntheticDisparity) {
  const SyntheticPair p = makeSyntheticPair(320, 240, 63, 3);
  for (const std::string backend : {"sgbm", "bm"})
    for (const std::string mode : {"sgbm", "hh", "sgbm_3way", "hh4"}) {
      if (backend == "bm" && mode != "sgbm") continue;
      StereoConfig cfg;
      cfg.matcher = backend;
      cfg.sgbm_mode = mode;
      cfg.num_disparities_px = 64;
      cfg.block_size_px = backend == "bm" ? 9 : 5;
      const cv::Mat d = makeMatcher(cfg)->compute(p.left, p.right);
      ASSERT_EQ(d.type(), CV_32FC1);
      // Score away from the left border, where the search range leaves the image.
      const cv::Rect roi(64, 0, 256, 240);
      const auto e = evaluateDisparity(d(roi).clone(), p.disparity(roi).clone());
      SCOPED_TRACE(backend + "/" + mode);
      EXPECT_LT(e.all.bad_1, 1.0);
      EXPECT_LT(e.all.invalid, backend == "bm" ? 10.0 : 3.0);
      EXPECT_LT(e.all.rms_err, 0.35);
    }
}

TEST(Matcher, BadInputIsAClearError) {
  StereoConfig cfg;
  auto m = makeMatcher(cfg);
  cv::Mat a(100, 200, CV_8U, cv::Scalar(0)), b(100, 190, CV_8U, cv::Scalar(0));
  try {
    m->compute(a, b);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::Input);
    EXPECT_NE(std::string(e.what()).find("right image is 190 x 100"), std::string::npos);
  }
  cv::Mat narrow(100, 60, CV_8U, cv::Scalar(0));
  try {
    m->compute(narrow, narrow);  // 64 disparities do not fit into 60 columns
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("impossible"), std::string::npos);
  }
  cv::Mat f32(100, 200, CV_32F);
  EXPECT_THROW(m->compute(f32, f32), Error);
  cfg.num_disparities_px = 40;
  EXPECT_THROW(makeMatcher(cfg), Error);
}

TEST(Depth, DisparityToDepthSigmaValidAndRange) {
  const StereoRig rig = testRig(64, 48);
  StereoConfig cfg;
  cfg.min_depth_m = 0.5;
  cfg.max_depth_m = 4.0;
  cfg.disparity_sigma_px = 0.3;
  cv::Mat d(48, 64, CV_32F, cv::Scalar(kNaN));
  const double fB = rig.left.fx * rig.baseline_m;
  d.at<float>(1, 1) = static_cast<float>(fB / 2.0);    // 2 m
  d.at<float>(1, 2) = static_cast<float>(fB / 0.4);    // 0.4 m: too near
  d.at<float>(1, 3) = static_cast<float>(fB / 5.0);    // 5 m: too far
  d.at<float>(1, 4) = -1.0f;                           // negative
  d.at<float>(1, 5) = 0.0f;
  cv::Mat intensity(48, 64, CV_8U, cv::Scalar(77));
  const DepthFrame f = depthFromDisparity(d, rig, cfg, intensity, 12.5);
  EXPECT_DOUBLE_EQ(f.timestamp_s, 12.5);
  EXPECT_EQ(f.validCount(), 1);
  EXPECT_NEAR(f.depth_m.at<float>(1, 1), 2.0, 1e-5);
  EXPECT_NEAR(f.sigma_m.at<float>(1, 1), 4.0 * 0.3 / fB, 1e-7);  // z^2 sigma_d / (f B)
  EXPECT_NEAR(f.sigma_m.at<float>(1, 1), rig.depthSigma(2.0, 0.3), 1e-7);
  EXPECT_EQ(f.valid.at<std::uint8_t>(1, 1), 255);
  for (int c = 2; c <= 5; ++c) {
    EXPECT_TRUE(std::isnan(f.depth_m.at<float>(1, c)));
    EXPECT_TRUE(std::isnan(f.sigma_m.at<float>(1, c)));
    EXPECT_EQ(f.valid.at<std::uint8_t>(1, c), 0);
  }
  EXPECT_EQ(f.intensity.at<std::uint8_t>(10, 10), 77);
  EXPECT_DOUBLE_EQ(f.min_depth_m, 0.5);
  EXPECT_DOUBLE_EQ(f.max_depth_m, 4.0);
  cv::Mat small(40, 64, CV_32F);
  EXPECT_THROW(depthFromDisparity(small, rig, cfg, cv::Mat(), 0), Error);
}

TEST(Depth, FixedPointRoundTripAndColour) {
  cv::Mat d(10, 10, CV_32F, cv::Scalar(12.3125f));
  d.at<float>(0, 0) = kNaN;
  const cv::Mat fixed = disparityToFixed16(d);
  EXPECT_EQ(fixed.type(), CV_16UC1);
  EXPECT_EQ(fixed.at<std::uint16_t>(1, 1), 197);  // 16 * 12.3125
  EXPECT_EQ(fixed.at<std::uint16_t>(0, 0), 0);
  const cv::Mat back = disparityFromFixed16(fixed);
  EXPECT_FLOAT_EQ(back.at<float>(1, 1), 12.3125f);
  EXPECT_TRUE(std::isnan(back.at<float>(0, 0)));
  const cv::Mat color = colorizeDisparity(d, 64);
  EXPECT_EQ(color.type(), CV_8UC3);
  EXPECT_EQ(color.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 0));
}

TEST(Depth, PipelineOnRectifiedRig) {
  const SyntheticPair p = makeSyntheticPair(320, 240, 63, 5);
  const StereoRig rig = testRig(320, 240);
  StereoConfig cfg;
  cfg.max_depth_m = 20.0;
  StereoPipeline pipeline(cfg, StereoCalibration::fromRig(rig));
  const auto r = pipeline.process(p.left, p.right, 3.0);
  EXPECT_EQ(r.depth.width(), 320);
  EXPECT_GT(r.depth.validCount(), 320 * 240 * 65 / 100);
  // Where valid, depth matches the true disparity's depth within a few model sigmas: nearly all
  // pixels within 4 sigma (a few matching outliers are what the model does not cover), and the
  // typical error well inside one sigma.
  int checked = 0, within = 0;
  std::vector<double> normalized;
  for (int y = 0; y < 240; y += 7)
    for (int x = 80; x < 320; x += 7) {
      if (!r.depth.valid.at<std::uint8_t>(y, x)) continue;
      const double z_true = rig.depthFromDisparity(p.disparity.at<float>(y, x));
      const double sigma = rig.depthSigma(z_true, cfg.disparity_sigma_px);
      const double err = std::abs(r.depth.depth_m.at<float>(y, x) - z_true);
      within += err <= 4.0 * sigma + 1e-3 ? 1 : 0;
      normalized.push_back(err / sigma);
      ++checked;
    }
  EXPECT_GT(checked, 500);
  EXPECT_GE(within, checked * 97 / 100);
  std::nth_element(normalized.begin(), normalized.begin() + normalized.size() / 2, normalized.end());
  EXPECT_LT(normalized[normalized.size() / 2], 1.0);
  cfg.num_disparities_px = 320;
  EXPECT_THROW(StereoPipeline(cfg, StereoCalibration::fromRig(rig)), Error);  // impossible range
}

TEST(Evaluation, MiddleburyFiguresOnAConstructedCase) {
  cv::Mat gt(1, 10, CV_32F), d(1, 10, CV_32F), mask(1, 10, CV_8U, cv::Scalar(255));
  for (int i = 0; i < 10; ++i) gt.at<float>(i) = 10.0f;
  const float est[10] = {10.0f, 10.3f, 10.7f, 11.5f, 13.0f, 16.0f, kNaN, 0.0f, 10.0f, 10.0f};
  for (int i = 0; i < 10; ++i) d.at<float>(i) = est[i];
  gt.at<float>(9) = std::numeric_limits<float>::infinity();  // unknown GT: ignored
  mask.at<std::uint8_t>(8) = 128;                             // occluded: only in "all"
  const auto e = evaluateDisparity(d, gt, mask);
  EXPECT_EQ(e.all.num_pixels, 9);
  EXPECT_EQ(e.nonocc.num_pixels, 8);
  // nonocc: errors 0, .3, .7, 1.5, 3, 6 and two invalid.
  EXPECT_NEAR(e.nonocc.bad_0_5, 100.0 * 4 / 8, 1e-9);
  EXPECT_NEAR(e.nonocc.bad_1, 100.0 * 3 / 8, 1e-9);
  EXPECT_NEAR(e.nonocc.bad_2, 100.0 * 2 / 8, 1e-9);
  EXPECT_NEAR(e.nonocc.bad_4, 100.0 * 1 / 8, 1e-9);
  EXPECT_NEAR(e.nonocc.invalid, 100.0 * 2 / 8, 1e-9);
  EXPECT_NEAR(e.nonocc.total_bad_2, 50.0, 1e-9);
  EXPECT_NEAR(e.nonocc.avg_err, (0 + 0.3 + 0.7 + 1.5 + 3 + 6) / 6.0, 1e-6);
  EXPECT_NEAR(e.nonocc.rms_err, std::sqrt((0.09 + 0.49 + 2.25 + 9 + 36) / 6.0), 1e-6);
  EXPECT_NEAR(e.all.invalid, 100.0 * 2 / 9, 1e-9);
  const Json j = toJson(e);
  EXPECT_TRUE(j.contains("all") && j.contains("nonocc"));
  EXPECT_TRUE(j["nonocc"].contains("total_bad_2"));
  EXPECT_THROW(evaluateDisparity(d, cv::Mat(1, 9, CV_32F)), Error);
}

TEST(DepthModel, EmpiricalErrorPerRangeFollowsTheModelOnRenderedPlanes) {
  // Fronto-parallel textured planes at known depths, rendered with sub-pixel disparities and
  // sensor noise; SGBM's empirical depth error per range bin against sigma_z = z^2 sigma_d/(fB).
  const StereoRig rig = testRig(320, 240);
  StereoConfig cfg;
  cfg.max_depth_m = 10.0;
  const std::vector<double> edges{0.6, 1.0, 1.6, 2.5, 4.0};
  cv::Mat depth_all(0, 320, CV_32F), truth_all(0, 320, CV_32F);
  std::mt19937 rng(11);
  std::normal_distribution<float> noise(0.0f, 1.5f);
  for (const double z : {0.7, 0.9, 1.2, 1.4, 1.8, 2.2, 2.8, 3.5}) {
    const double disp = rig.disparityFromDepth(z);
    SyntheticPair p = makeSyntheticPair(320 + 80, 240, static_cast<int>(std::ceil(disp)) + 2, static_cast<std::uint32_t>(z * 100));
    // Re-render with a constant disparity: right(x) = left(x + d).
    cv::Mat tex;
    p.left.convertTo(tex, CV_32F);
    cv::Mat mx(240, 320, CV_32F), my(240, 320, CV_32F), mxr(240, 320, CV_32F);
    for (int r = 0; r < 240; ++r)
      for (int c = 0; c < 320; ++c) {
        mx.at<float>(r, c) = static_cast<float>(c + 60);
        mxr.at<float>(r, c) = static_cast<float>(c + 60 + disp);
        my.at<float>(r, c) = static_cast<float>(r);
      }
    cv::Mat l, rr;
    cv::remap(tex, l, mx, my, cv::INTER_CUBIC);
    cv::remap(tex, rr, mxr, my, cv::INTER_CUBIC);
    for (cv::Mat* im : {&l, &rr})
      for (int r = 0; r < 240; ++r)
        for (int c = 0; c < 320; ++c) im->at<float>(r, c) += noise(rng);
    cv::Mat l8, r8;
    l.convertTo(l8, CV_8U);
    rr.convertTo(r8, CV_8U);
    cfg.num_disparities_px = std::max(64, (static_cast<int>(disp) + 31) / 16 * 16);
    StereoPipeline pipeline(cfg, StereoCalibration::fromRig(rig));
    const auto res = pipeline.process(l8, r8);
    cv::Mat truth(240, 320, CV_32F, cv::Scalar(static_cast<float>(z)));
    truth(cv::Rect(0, 0, cfg.num_disparities_px + 8, 240)).setTo(kNaN);  // left border: no match possible
    depth_all.push_back(res.depth.depth_m);
    truth_all.push_back(truth);
  }
  std::int64_t outliers = 0;
  const auto bins = depthErrorByRange(depth_all, truth_all, rig, cfg.disparity_sigma_px, edges, 5.0, &outliers);
  // The model's form: the disparity noise implied by each bin, rms / (z^2 / (f B)), must be the
  // same at every range (within a factor 1.5), i.e. the error grows with z^2. Its level on this
  // clean, noise-light renderer (~0.05 px with the sub-pixel refinement, ~0.1 px without) is
  // below the default sigma_d, which is calibrated on the simulator's renders
  // (test_sim_depth_model.cpp).
  double mean_implied = 0;
  for (const auto& b : bins) {
    ASSERT_GT(b.count, 10000) << b.z_min_m;
    mean_implied += b.ratio() * cfg.disparity_sigma_px / static_cast<double>(bins.size());
  }
  EXPECT_GT(mean_implied, 0.02);
  EXPECT_LT(mean_implied, cfg.disparity_sigma_px);
  for (const auto& b : bins) {
    SCOPED_TRACE(::testing::Message() << b.z_min_m << "-" << b.z_max_m << " m: rms " << b.rms_error_m << " model " << b.model_sigma_m);
    const double implied = b.ratio() * cfg.disparity_sigma_px;
    EXPECT_GT(implied, mean_implied / 1.5);
    EXPECT_LT(implied, mean_implied * 1.5);
  }
  EXPECT_LT(static_cast<double>(outliers), 0.01 * static_cast<double>(depth_all.total()));
}
