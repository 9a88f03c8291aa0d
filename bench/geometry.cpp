// Core geometry micro-benchmarks: the polygon operations the segmentation runs per region.
#include <benchmark/benchmark.h>

#include <random>

#include "footfall/core/polygon.hpp"

namespace {

std::vector<Eigen::Vector2d> randomPoints(int n) {
  std::mt19937 rng(1);
  std::normal_distribution<double> d(0.0, 0.2);
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < n; ++i) pts.emplace_back(d(rng), d(rng));
  return pts;
}

void BM_ConvexHull(benchmark::State& state) {
  const auto pts = randomPoints(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(footfall::ConvexPolygon2::fromVertices(pts));
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_ConvexHull)->Range(64, 16384)->Complexity();

void BM_FootShrink(benchmark::State& state) {
  const auto region = footfall::ConvexPolygon2::fromVertices(randomPoints(2000));
  const auto foot = footfall::ConvexPolygon2::rectangle(0.21, 0.11);
  for (auto _ : state) benchmark::DoNotOptimize(region.minkowskiShrink(foot));
}
BENCHMARK(BM_FootShrink);

}  // namespace

BENCHMARK_MAIN();
