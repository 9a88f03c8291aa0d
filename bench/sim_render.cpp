// Stereo rendering throughput (issue acceptance: >= 5 pairs/s at 512x512 with anti-aliasing
// and shadows on 2 cores). Also `footfall bench render`.

#include <benchmark/benchmark.h>

#include "footfall/core/angles.hpp"
#include "footfall/sim/render.hpp"

namespace {

using namespace footfall;
using namespace footfall::sim;

void BM_RenderPair(benchmark::State& state) {
  RandomCourseParams params;
  params.seed = 3;
  const World world(generateRandomCourse(params));
  SimConfig config;
  config.camera.samples_per_pixel = static_cast<int>(state.range(0));
  config.camera.shadows = state.range(1) != 0;
  config.threads = static_cast<int>(state.range(2));
  const StereoRenderer renderer(world, config);
  const Eigen::Isometry3d T = cameraPoseLooking({0.1, 0.0, 1.65}, 0.0, degToRad(45.0));
  int frame = 0;
  for (auto _ : state) {
    const auto scene = world.sceneAt(0.0);
    StereoFrame f = renderer.render(*scene, T, frame++);
    benchmark::DoNotOptimize(f.left.data);
  }
  state.counters["pairs_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
// Arguments: samples per pixel, shadows on/off, threads (0 = all cores; 1 = per-core cost).
BENCHMARK(BM_RenderPair)->ArgNames({"spp", "shadows", "threads"})->Args({4, 1, 0})->Args({4, 1, 1})->Args({1, 1, 1})->Args({4, 0, 1})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
