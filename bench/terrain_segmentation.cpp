// Segmentation time per heightmap (issue acceptance: <= 10 ms for a 4 x 4 m map at 1 cm cells),
// inner convex regions side by side with the paper-style convex-hull regions on the same maps.
// Counters: regions, and the unsupported fraction of each against the analytic ground truth.

#include <benchmark/benchmark.h>

#include <map>
#include <utility>

#include "footfall/terrain/block_field.hpp"
#include "footfall/terrain/segmentation.hpp"

using namespace footfall;
using namespace footfall::terrain;

namespace {

struct Scene {
  BlockField field;
  Heightmap map;
};

const Scene& scene() {
  static const Scene s = [] {
    Scene sc;
    sc.field = cinderBlockCourse(4.0, 5, 6);  // 4 m of rows, 5 lanes of 0.8 m: a 4 x 4 m field
    GridGeometry g;
    g.origin = Eigen::Vector2d(0.005, -0.395);  // cell boundaries meet the block edges
    g.resolution_m = 0.01;
    g.rows = 400;
    g.cols = 400;
    sc.map = sc.field.rasterize(g, 1e-6f, 20);
    return sc;
  }();
  return s;
}

void run(benchmark::State& state, RegionShape shape, bool remove_ground = true) {
  const Scene& s = scene();
  TerrainConfig config;
  config.remove_ground = remove_ground;
  config.threads = static_cast<int>(state.range(0));
  SegmentationResult result;
  for (auto _ : state) {
    result = segmentTerrain(s.map, config, FootConfig{}, shape);
    benchmark::DoNotOptimize(result.regions.regions.data());
  }
  // The (slow) evaluation once per configuration, not after every batch of iterations.
  static std::map<std::pair<int, bool>, double> unsupported;
  const auto key = std::make_pair(static_cast<int>(shape), remove_ground);
  if (!unsupported.contains(key)) {
    RegionEvalOptions opt;
    opt.sample_spacing_m = 0.02;
    opt.yaw_samples = 5;
    unsupported[key] = evaluateRegions(result.regions, s.field.query(), contactPatch(FootConfig{}), opt).unsupported_fraction;
  }
  state.counters["regions"] = static_cast<double>(result.regions.regions.size());
  state.counters["unsupported_fraction"] = unsupported[key];
  state.counters["surface_ms"] = result.timings.surface_ms;
  state.counters["cluster_ms"] = result.timings.cluster_ms;
  state.counters["segments_ms"] = result.timings.segments_ms;
  state.counters["regions_ms"] = result.timings.regions_ms;
  state.counters["cells"] = static_cast<double>(s.map.geometry.rows) * s.map.geometry.cols;
}

void BM_SegmentInner(benchmark::State& state) { run(state, RegionShape::Inner); }
void BM_SegmentConvexHull(benchmark::State& state) { run(state, RegionShape::ConvexHull); }
// As the walking loop runs it: the floor is kept (the robot walks on it between the blocks).
void BM_SegmentInnerWithFloor(benchmark::State& state) { run(state, RegionShape::Inner, false); }

void BM_SurfaceAnalysis(benchmark::State& state) {
  const Scene& s = scene();
  const TerrainConfig config;
  for (auto _ : state) {
    auto a = analyzeSurface(s.map, config);
    benchmark::DoNotOptimize(a.planar.data());
  }
}

}  // namespace

BENCHMARK(BM_SegmentInner)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_SegmentInnerWithFloor)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_SegmentConvexHull)->Arg(2)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_SurfaceAnalysis)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_MAIN();
