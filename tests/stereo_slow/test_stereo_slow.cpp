// Longer real-data checks (label stereo_slow; skipped by the sanitizer run). Figures are in
// docs/results/stereo.md.

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "common/test_data.hpp"
#include "footfall/io/stereo_dataset.hpp"
#include "footfall/stereo/chessboard.hpp"
#include "footfall/stereo/evaluation.hpp"
#include "footfall/stereo/matcher.hpp"
#include "footfall/stereo/speckle.hpp"

using namespace footfall;
using namespace footfall::stereo;

TEST(StereoSlow, MiddleburyAllScenesBad2) {
  FOOTFALL_REQUIRE_DATA("middlebury-2014-trainingQ");
  const auto root = test::dataRoot() / "middlebury-2014-trainingQ";
  const char* scenes[] = {"Adirondack", "ArtL",       "Jadeplant", "Motorcycle", "MotorcycleE", "Piano",   "PianoL", "Pipes",
                          "Playroom",   "Playtable",  "PlaytableP", "Recycle",   "Shelves",     "Teddy",   "Vintage"};
  double sum_ours = 0, sum_ref = 0;
  for (const char* scene : scenes) {
    const auto dir = root / "MiddEval3" / "trainingQ" / scene, gtdir = root / "MiddEval3GT" / "trainingQ" / scene;
    const auto calib = io::readMiddleburyCalib(dir / "calib.txt");
    const cv::Mat l = cv::imread((dir / "im0.png").string(), cv::IMREAD_GRAYSCALE);
    const cv::Mat r = cv::imread((dir / "im1.png").string(), cv::IMREAD_GRAYSCALE);
    const cv::Mat mask = cv::imread((gtdir / "mask0nocc.png").string(), cv::IMREAD_GRAYSCALE);
    const cv::Mat gt = io::readPfm(gtdir / "disp0GT.pfm");
    StereoConfig cfg;
    cfg.num_disparities_px = (calib.ndisp + 15) / 16 * 16;
    cv::Mat d = makeMatcher(cfg)->compute(l, r);
    removeSpeckles(d, cfg.speckleMinAreaPx(d.cols, d.rows), cfg.speckle_max_diff_px);
    const auto ours = evaluateDisparity(d, gt, mask);
    const auto ref = evaluateDisparity(makeOpenCvDefaultSgbm(cfg.num_disparities_px)->compute(l, r), gt, mask);
    SCOPED_TRACE(scene);
    // Per scene, measured 2.87 % (MotorcycleE) to 13.35 % (Shelves).
    EXPECT_LT(ours.nonocc.bad_2, 16.0);
    sum_ours += ours.nonocc.bad_2;
    sum_ref += ref.nonocc.bad_2;
  }
  const double mean_ours = sum_ours / 15.0, mean_ref = sum_ref / 15.0;
  // Measured mean: 6.33 % for the default matcher, 22.76 % for OpenCV's SGBM defaults.
  EXPECT_LT(mean_ours, 7.5);
  EXPECT_LT(mean_ours, 0.5 * mean_ref);
}

TEST(StereoSlow, ChessboardCalibrationRms) {
  FOOTFALL_REQUIRE_DATA("opencv-samples-stereo");
  const auto dir = test::dataRoot() / "opencv-samples-stereo";
  std::vector<ChessboardPair> pairs;
  for (const auto& [l, r] : findChessboardPairFiles(dir))
    pairs.push_back({l.filename().string(), cv::imread(l.string(), cv::IMREAD_GRAYSCALE), cv::imread(r.string(), cv::IMREAD_GRAYSCALE)});
  EXPECT_EQ(pairs.size(), 13u);  // left/right 01..14 without 10
  const auto res = calibrateFromChessboards(pairs, parseBoardSize("9x6", 0.025));
  EXPECT_GE(res.pairs_used, 10);
  // Measured values are in docs/results/stereo.md.
  EXPECT_LT(res.rms_px, 0.6);
  EXPECT_LT(res.mean_vertical_disparity_px, 0.5);
  EXPECT_GT(res.calibration.baselineM(), 0.05);
  EXPECT_LT(res.calibration.baselineM(), 0.2);
}
