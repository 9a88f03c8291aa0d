// Fusion stages alone on the frames of `footfall bench fusion` (512x512, 1 cm voxels, 4 cm
// truncation):
//  - BM_Integrate: the portable voxel loop against the AVX2 kernel. Each variant first fuses
//    the whole sequence once, then every iteration integrates the next frame of the sequence
//    (cyclically) into that volume, so both see the same frames in the same order and states.
//    Args: simd (0 portable, 1 AVX2 where the CPU has it), threads.
//  - BM_Raycast: the tracking model's raycast (256x256) of the fused volume from each frame's
//    pose in turn, the scalar march against eight rays per AVX2 register. Args: simd, threads.
//
//   build/bench/bench_fusion_stages [--benchmark_repetitions=N]
#include <benchmark/benchmark.h>

#include <memory>

#include "footfall/fusion/bench.hpp"
#include "footfall/fusion/frame.hpp"
#include "footfall/fusion/raycast.hpp"
#include "footfall/fusion/tsdf_volume.hpp"

namespace {

using namespace footfall;

const fusion::FusionBenchScene& benchScene() {
  static const fusion::FusionBenchScene scene = fusion::fusionBenchScene(fusion::FusionBenchOptions{});
  return scene;
}

fusion::FusionFrame frameAt(const fusion::FusionBenchScene& scene, std::size_t i) {
  fusion::FusionFrame f;
  f.camera = scene.camera;
  f.depth_m = {scene.depth_m[i].data(), scene.camera.width, scene.camera.height, 0};
  f.sigma_m = {scene.sigma_m[i].data(), scene.camera.width, scene.camera.height, 0};
  return f;
}

/// Fuses the whole sequence once into a volume placed where the pipeline puts the window
/// (ahead of the camera, below it).
void fuseSequence(const fusion::FusionBenchScene& scene, fusion::TsdfVolume& volume) {
  const fusion::FusionConfig& c = volume.config();
  volume.centreOn(scene.T_world_camera[scene.T_world_camera.size() / 2].translation() + Eigen::Vector3d(c.window_ahead_m, 0, c.window_height_offset_m));
  for (std::size_t i = 0; i < scene.depth_m.size(); ++i) volume.integrate(frameAt(scene, i), scene.T_world_camera[i]);
}

void BM_Integrate(benchmark::State& state) {
  const fusion::FusionBenchScene& scene = benchScene();
  fusion::FusionConfig config;
  config.voxel_size_m = 0.01;
  config.truncation_m = 0.04;
  config.simd = state.range(0) != 0;
  config.threads = static_cast<int>(state.range(1));
  fusion::TsdfVolume volume(config);
  if (config.simd && !volume.usesSimd()) {
    state.SkipWithError("this CPU has no AVX2");
    return;
  }
  fuseSequence(scene, volume);
  std::size_t i = 0;
  std::int64_t updated = 0;
  for (auto _ : state) {
    const auto stats = volume.integrate(frameAt(scene, i), scene.T_world_camera[i]);
    updated += stats.voxels_updated;
    i = (i + 1) % scene.depth_m.size();
  }
  state.counters["voxels_updated_per_frame"] = benchmark::Counter(double(updated) / double(state.iterations()));
}
BENCHMARK(BM_Integrate)->ArgNames({"simd", "threads"})->Args({0, 1})->Args({1, 1})->Args({0, 2})->Args({1, 2})->Unit(benchmark::kMillisecond);

void BM_Raycast(benchmark::State& state) {
  const fusion::FusionBenchScene& scene = benchScene();
  fusion::FusionConfig config;
  config.voxel_size_m = 0.01;
  config.truncation_m = 0.04;
  config.simd = state.range(0) != 0;
  config.threads = static_cast<int>(state.range(1));
  fusion::TsdfVolume volume(config);
  if (config.simd && !volume.usesSimd()) {
    state.SkipWithError("this CPU has no AVX2");
    return;
  }
  fuseSequence(scene, volume);
  const PinholeCamera model_camera = scene.camera.scaled(0.5);
  fusion::RaycastOptions options = fusion::RaycastOptions::fromConfig(config);
  options.min_observations = 1;  // as the pipeline's tracking model
  fusion::RaycastImages images;
  std::size_t i = 0;
  std::int64_t valid = 0;
  for (auto _ : state) {
    fusion::raycast(volume, model_camera, scene.T_world_camera[i], options, images);
    valid += images.validCount();
    i = (i + 1) % scene.depth_m.size();
  }
  state.counters["valid_pixels_per_frame"] = benchmark::Counter(double(valid) / double(state.iterations()));
}
BENCHMARK(BM_Raycast)->ArgNames({"simd", "threads"})->Args({0, 1})->Args({1, 1})->Args({0, 2})->Args({1, 2})->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
