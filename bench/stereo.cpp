// Google Benchmark: the stereo matchers (every OpenCV SGBM mode and StereoBM) and the paper's
// speckle filter side by side with its peer, OpenCV's filterSpeckles, on synthetic pairs.
// `footfall bench stereo` reports the same set as JSON.

#include <cmath>

#include <benchmark/benchmark.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "footfall/stereo/benchmark.hpp"
#include "footfall/stereo/matcher.hpp"
#include "footfall/stereo/speckle.hpp"

using namespace footfall::stereo;

namespace {
const char* kModes[] = {"sgbm", "hh", "sgbm_3way", "hh4", "bm"};

void BM_Matcher(benchmark::State& state) {
  const int size = static_cast<int>(state.range(0)), ndisp = size / 8;
  const std::string mode = kModes[state.range(1)];
  cv::setNumThreads(2);
  const SyntheticPair p = makeSyntheticPair(size, size, ndisp - 1);
  StereoConfig cfg;
  cfg.num_disparities_px = ndisp;
  if (mode == "bm") {
    cfg.matcher = "bm";
    cfg.block_size_px = 9;
  } else {
    cfg.sgbm_mode = mode;
  }
  auto m = makeMatcher(cfg);
  for (auto _ : state) benchmark::DoNotOptimize(m->compute(p.left, p.right));
  state.SetLabel(mode);
}
BENCHMARK(BM_Matcher)->ArgsProduct({{512, 1024}, {0, 1, 2, 3, 4}})->Unit(benchmark::kMillisecond)->UseRealTime();

cv::Mat sgbmDisparity(int size) {
  const SyntheticPair p = makeSyntheticPair(size, size, size / 8 - 1);
  StereoConfig cfg;
  cfg.num_disparities_px = size / 8;
  cfg.uniqueness_ratio_pct = 0;  // keep the speckles for the filter to find
  return makeMatcher(cfg)->compute(p.left, p.right);
}

void BM_SpeckleFilter(benchmark::State& state) {
  const int size = static_cast<int>(state.range(0));
  const cv::Mat d = sgbmDisparity(size);
  const StereoConfig cfg;
  for (auto _ : state) {
    cv::Mat c = d.clone();
    benchmark::DoNotOptimize(removeSpeckles(c, cfg.speckleMinAreaPx(size, size), cfg.speckle_max_diff_px));
  }
}
BENCHMARK(BM_SpeckleFilter)->Arg(512)->Arg(1024)->Unit(benchmark::kMillisecond);

void BM_OpenCvFilterSpeckles(benchmark::State& state) {
  const int size = static_cast<int>(state.range(0));
  const cv::Mat d = sgbmDisparity(size);
  cv::Mat fixed(d.size(), CV_16S);
  for (int r = 0; r < d.rows; ++r)
    for (int c = 0; c < d.cols; ++c)
      fixed.at<short>(r, c) = std::isnan(d.at<float>(r, c)) ? short(-16) : static_cast<short>(std::lround(16 * d.at<float>(r, c)));
  const StereoConfig cfg;
  for (auto _ : state) {
    cv::Mat c = fixed.clone();
    cv::filterSpeckles(c, -16, cfg.speckleMinAreaPx(size, size), 16.0 * cfg.speckle_max_diff_px);
    benchmark::DoNotOptimize(c.data);
  }
}
BENCHMARK(BM_OpenCvFilterSpeckles)->Arg(512)->Arg(1024)->Unit(benchmark::kMillisecond);
}  // namespace

BENCHMARK_MAIN();
