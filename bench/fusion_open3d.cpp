// footfall fusion vs Open3D's VoxelBlockGrid (tensor TSDF), side by side on the same frames:
// integration + raycast time per frame and the height error of the fused terrain. Built only
// when Open3D is found; `footfall bench fusion` runs it.
//   bench_fusion_open3d [--frames N] [--threads T] [--json FILE]

#include <omp.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>
#include <unordered_map>

#include <open3d/core/Tensor.h>
#include <open3d/t/geometry/Image.h>
#include <open3d/t/geometry/PointCloud.h>
#include <open3d/t/geometry/VoxelBlockGrid.h>

#include "footfall/core/error.hpp"
#include "footfall/core/json.hpp"
#include "footfall/core/profiler.hpp"
#include "footfall/fusion/bench.hpp"
#include "footfall/core/memory.hpp"

namespace {

using namespace footfall;
namespace o3c = open3d::core;
namespace o3g = open3d::t::geometry;

struct PeerResult {
  std::vector<double> integrate_ms, raycast_ms;
  fusion::HeightErrorStats height;
};

o3c::Tensor intrinsicTensor(const PinholeCamera& c) {
  return o3c::Tensor(std::vector<double>{c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1}, {3, 3}, o3c::Float64);
}

PeerResult benchOpen3d(const fusion::FusionBenchScene& scene, const fusion::FusionBenchOptions& o) {
  const o3c::Device cpu("CPU:0");
  const float trunc_multiplier = static_cast<float>(o.truncation_m / o.voxel_size_m);
  o3g::VoxelBlockGrid grid({"tsdf", "weight"}, {o3c::Float32, o3c::Float32}, {{1}, {1}}, static_cast<float>(o.voxel_size_m), 8, 60000, cpu);
  const o3c::Tensor K = intrinsicTensor(scene.camera);
  PinholeCamera half = scene.camera;
  half.width /= 2;
  half.height /= 2;
  half.fx /= 2;
  half.fy /= 2;
  half.cx = (scene.camera.cx + 0.5) / 2 - 0.5;
  half.cy = (scene.camera.cy + 0.5) / 2 - 0.5;
  const o3c::Tensor K_half = intrinsicTensor(half);
  PeerResult res;
  std::vector<float> depth(std::size_t(scene.camera.width) * scene.camera.height);
  for (std::size_t f = 0; f < scene.depth_m.size(); ++f) {
    for (std::size_t i = 0; i < depth.size(); ++i) depth[i] = std::isfinite(scene.depth_m[f][i]) ? scene.depth_m[f][i] : 0.0f;
    const Eigen::Matrix4d E = scene.T_world_camera[f].inverse().matrix();
    std::vector<double> e(16);
    for (int i = 0; i < 16; ++i) e[i] = E(i / 4, i % 4);
    const o3c::Tensor extrinsic(e, {4, 4}, o3c::Float64);
    const o3g::Image image(o3c::Tensor(depth, {scene.camera.height, scene.camera.width, 1}, o3c::Float32));
    const auto t0 = std::chrono::steady_clock::now();
    const o3c::Tensor blocks = grid.GetUniqueBlockCoordinates(image, K, extrinsic, 1.0f, 4.0f, trunc_multiplier);
    grid.Integrate(blocks, image, K, extrinsic, 1.0f, 4.0f, trunc_multiplier);
    const auto t1 = std::chrono::steady_clock::now();
    const auto rc = grid.RayCast(blocks, K_half, extrinsic, half.width, half.height, {"depth", "normal"}, 1.0f, 0.3f, 4.0f, 1.0f,
                                 trunc_multiplier, 8);
    const auto t2 = std::chrono::steady_clock::now();
    if (rc.at("depth").NumElements() != std::int64_t(half.width) * half.height) fail(ErrorCategory::Internal, "Open3D raycast size mismatch");
    res.integrate_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    res.raycast_ms.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
  }
  // Terrain from the fused surface: highest zero-crossing point per 1 cm column.
  const o3g::PointCloud cloud = grid.ExtractPointCloud(1.0f);
  const o3c::Tensor pts = cloud.GetPointPositions().To(o3c::Float32).Contiguous();
  const float* p = pts.GetDataPtr<float>();
  const GridGeometry& g = scene.eval_grid;
  std::vector<float> top(std::size_t(g.rows) * g.cols, -INFINITY);
  for (std::int64_t i = 0; i < pts.GetLength(); ++i) {
    const auto cell = g.cellAt(p[3 * i], p[3 * i + 1]);
    if (!cell) continue;
    float& t = top[std::size_t((*cell)[0]) * g.cols + (*cell)[1]];
    t = std::max(t, p[3 * i + 2]);
  }
  res.height = fusion::heightErrors(scene, [&](double x, double y) -> std::optional<double> {
    const auto cell = g.cellAt(x, y);
    if (!cell) return std::nullopt;
    const float t = top[std::size_t((*cell)[0]) * g.cols + (*cell)[1]];
    return std::isfinite(t) ? std::optional<double>(t) : std::nullopt;
  });
  return res;
}

int run(int argc, char** argv) {
  fusion::FusionBenchOptions o;
  std::string json_file;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) fail(ErrorCategory::Input, "option {} needs a value", a);
    if (a == "--frames") o.frames = std::stoi(argv[++i]);
    else if (a == "--threads") o.threads = std::stoi(argv[++i]);
    else if (a == "--json") json_file = argv[++i];
    else fail(ErrorCategory::Input, "unknown option '{}' (use --frames N --threads T --json FILE)", a);
  }
  omp_set_num_threads(o.threads);
  const fusion::FusionBenchScene scene = fusion::fusionBenchScene(o);
  const fusion::FusionBenchResult ours = fusion::benchFootfallFusion(scene, o);
  const PeerResult peer = benchOpen3d(scene, o);
  Json j = fusion::fusionBenchJson(o, ours);
  std::vector<double> peer_sum;
  for (std::size_t i = 0; i < peer.integrate_ms.size(); ++i) peer_sum.push_back(peer.integrate_ms[i] + peer.raycast_ms[i]);
  const double ours_p50 = j["footfall_ms_p50"].get<double>(), peer_p50 = percentile(peer_sum, 0.5);
  j["open3d_ms_p50"] = peer_p50;
  j["open3d_integrate_ms_p50"] = percentile(peer.integrate_ms, 0.5);
  j["open3d_raycast_ms_p50"] = percentile(peer.raycast_ms, 0.5);
  j["speedup"] = peer_p50 / ours_p50;
  j["open3d_height_rmse_m"] = peer.height.rmse_m;
  j["open3d_height_mean_m"] = peer.height.mean_m;
  j["open3d_height_p95_m"] = peer.height.p95_abs_m;
  j["open3d_height_coverage"] = peer.height.coverage;
  j["peak_memory_mb"] = fusion::peakMemoryMb();  // both pipelines, this process
  j["load_average_after_open3d"] = fusion::loadAverage();
  if (!json_file.empty()) writeJsonFile(json_file, j);
  std::cout << j.dump(2) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  footfall::retainFreedHeapMemory();  // the same allocator settings as the footfall side
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "bench_fusion_open3d: " << e.what() << "\n";
    return 2;
  }
}
