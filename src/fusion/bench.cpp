#include "footfall/fusion/bench.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <string>

#include "footfall/core/error.hpp"
#include "footfall/core/profiler.hpp"
#include "footfall/fusion/pipeline.hpp"

namespace footfall::fusion {

namespace {

double intersect(const FusionBenchScene& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double best = d.z() < -1e-9 ? -o.z() / d.z() : INFINITY;  // floor z = 0
  for (const auto& b : s.boxes) {
    double t0 = 0, t1 = best;
    bool hit = true;
    for (int a = 0; a < 3 && hit; ++a) {
      if (std::abs(d[a]) < 1e-12) {
        hit = o[a] >= b.lo[a] && o[a] <= b.hi[a];
        continue;
      }
      double ta = (b.lo[a] - o[a]) / d[a], tb = (b.hi[a] - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      hit = t0 <= t1;
    }
    if (hit && t0 > 0 && t0 < best) best = t0;
  }
  return best;
}

}  // namespace

double FusionBenchScene::heightAt(double x, double y) const {
  double h = 0;
  for (const auto& b : boxes)
    if (x >= b.lo.x() && x <= b.hi.x() && y >= b.lo.y() && y <= b.hi.y()) h = std::max(h, b.hi.z());
  return h;
}

bool FusionBenchScene::awayFromEdges(double x, double y, double m) const {
  for (const auto& b : boxes) {
    const bool near_x = x > b.lo.x() - m && x < b.hi.x() + m, near_y = y > b.lo.y() - m && y < b.hi.y() + m;
    const bool inner_x = x > b.lo.x() + m && x < b.hi.x() - m, inner_y = y > b.lo.y() + m && y < b.hi.y() - m;
    if (near_x && near_y && !(inner_x && inner_y)) return false;
  }
  return true;
}

FusionBenchScene fusionBenchScene(const FusionBenchOptions& o) {
  if (o.frames < 2 || o.width < 32 || o.height < 32) fail(ErrorCategory::Input, "fusion bench: needs >= 2 frames of at least 32x32");
  FusionBenchScene s;
  const double fov = 80 * M_PI / 180;
  s.camera.width = o.width;
  s.camera.height = o.height;
  s.camera.fx = s.camera.fy = 0.5 * o.width / std::tan(0.5 * fov);
  s.camera.cx = 0.5 * (o.width - 1);
  s.camera.cy = 0.5 * (o.height - 1);
  // Two rows of blocks 10-30 cm high, 40 cm apart, as on the paper's block courses.
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 2; ++j) {
      const double x0 = 1.0 + 0.5 * i, y0 = -0.45 + 0.5 * j, h = 0.10 + 0.05 * ((i + 2 * j) % 5);
      s.boxes.push_back({Eigen::Vector3d(x0, y0, 0), Eigen::Vector3d(x0 + 0.4, y0 + 0.4, h)});
    }
  std::mt19937 rng(42);
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  const double pitch = 50 * M_PI / 180;
  for (int f = 0; f < o.frames; ++f) {
    // Walking forward 1 cm per frame with a small sway (head motion of a walking robot).
    const double yaw = 0.03 * std::sin(0.4 * f);
    const Eigen::Vector3d zc(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), -std::sin(pitch));
    const Eigen::Vector3d xc(std::sin(yaw), -std::cos(yaw), 0);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear().col(0) = xc;
    T.linear().col(1) = zc.cross(xc);
    T.linear().col(2) = zc;
    T.translation() = Eigen::Vector3d(0.01 * f, 0.01 * std::sin(0.3 * f), 1.2 + 0.005 * std::sin(0.7 * f));
    s.T_world_camera.push_back(T);
    std::vector<float> depth(std::size_t(o.width) * o.height, NAN), sigma(depth.size(), NAN);
    for (int v = 0; v < o.height; ++v)
      for (int u = 0; u < o.width; ++u) {
        const Eigen::Vector3d r = s.camera.ray(u, v);
        const double len = r.norm();
        const double t = intersect(s, T.translation(), T.linear() * r / len);
        const double z = t / len;
        if (!std::isfinite(t) || z > 4.0) continue;
        const float sz = static_cast<float>(o.noise_sigma_at_1m * z * z);
        depth[std::size_t(v) * o.width + u] = static_cast<float>(z) + sz * gauss(rng);
        sigma[std::size_t(v) * o.width + u] = sz;
      }
    s.depth_m.push_back(std::move(depth));
    s.sigma_m.push_back(std::move(sigma));
  }
  s.eval_grid = GridGeometry::covering(0.9, 3.5, -0.6, 0.5, 0.01);
  return s;
}

HeightErrorStats summariseHeightErrors(std::vector<double> errors, int cells) {
  HeightErrorStats st;
  st.cells = cells;
  st.coverage = cells > 0 ? double(errors.size()) / cells : 0.0;
  if (errors.empty()) {
    st.rmse_m = st.mean_m = st.p95_abs_m = NAN;
    return st;
  }
  double sum = 0, sq = 0;
  std::vector<double> abs_err;
  for (double e : errors) {
    sum += e;
    sq += e * e;
    abs_err.push_back(std::abs(e));
  }
  st.mean_m = sum / errors.size();
  st.rmse_m = std::sqrt(sq / errors.size());
  st.p95_abs_m = percentile(abs_err, 0.95);
  return st;
}

FusionBenchResult benchFootfallFusion(const FusionBenchScene& scene, const FusionBenchOptions& o) {
  FusionConfig cfg;
  cfg.voxel_size_m = o.voxel_size_m;
  cfg.truncation_m = o.truncation_m;
  cfg.threads = o.threads;
  cfg.tracking.mode = "fused";
  FusionPipeline pipe(cfg);
  FusionBenchResult res;
  Heightmap map;
  const GridGeometry grid = GridGeometry::covering(0.5, 4.0, -1.0, 1.0, cfg.heightmap_resolution_m);
  for (std::size_t f = 0; f < scene.depth_m.size(); ++f) {
    FusionFrame frame;
    frame.camera = scene.camera;
    frame.depth_m = {scene.depth_m[f].data(), scene.camera.width, scene.camera.height, 0};
    frame.sigma_m = {scene.sigma_m[f].data(), scene.camera.width, scene.camera.height, 0};
    frame.timestamp_s = 0.1 * f;
    frame.T_world_camera_prior = scene.T_world_camera[f];
    ScopedTimer whole(pipe.profiler(), "frame");
    pipe.process(frame);
    map = pipe.heightmap(grid);
  }
  const Profiler& p = pipe.profiler();
  res.integrate_ms = p.samples("integrate");
  res.heightmap_ms = p.samples("heightmap");
  res.raycast_ms = p.samples("raycast");
  res.track_ms = p.samples("track");
  res.frame_ms = p.samples("frame");
  res.height = heightErrors(scene, [&](double x, double y) { return map.heightAt(x, y); });
  res.volume_memory_mb = pipe.volume().memoryBytes() / 1e6;
  res.simd = pipe.volume().usesSimd();
  res.raycast_width = scene.camera.width / 2;
  res.raycast_height = scene.camera.height / 2;
  return res;
}

std::vector<double> loadAverage() {
  std::ifstream in("/proc/loadavg");
  std::vector<double> load(3);
  if (!(in >> load[0] >> load[1] >> load[2])) return {};
  return load;
}

double peakMemoryMb() {
  std::ifstream in("/proc/self/status");
  std::string key;
  while (in >> key) {
    if (key == "VmHWM:") {
      double kb = 0;
      in >> kb;
      return kb / 1024.0;
    }
    std::getline(in, key);
  }
  return 0;
}

Json fusionBenchJson(const FusionBenchOptions& o, const FusionBenchResult& r) {
  auto p50 = [](const std::vector<double>& v) { return v.empty() ? NAN : percentile(v, 0.5); };
  std::vector<double> int_hm;
  for (std::size_t i = 0; i < r.integrate_ms.size() && i < r.heightmap_ms.size(); ++i) int_hm.push_back(r.integrate_ms[i] + r.heightmap_ms[i]);
  std::vector<double> int_rc;
  for (std::size_t i = 0; i < r.integrate_ms.size() && i < r.raycast_ms.size(); ++i) int_rc.push_back(r.integrate_ms[i] + r.raycast_ms[i]);
  Json j;
  j["frames"] = o.frames;
  j["width"] = o.width;
  j["height"] = o.height;
  j["voxel_size_m"] = o.voxel_size_m;
  j["threads"] = o.threads;
  j["footfall_ms_p50"] = p50(int_rc);  // integrate + raycast, the work both pipelines do
  j["footfall_integrate_ms_p50"] = p50(r.integrate_ms);
  j["footfall_heightmap_ms_p50"] = p50(r.heightmap_ms);
  j["footfall_integrate_heightmap_ms_p50"] = p50(int_hm);
  j["footfall_raycast_ms_p50"] = p50(r.raycast_ms);
  j["footfall_raycast_size"] = {r.raycast_width, r.raycast_height};
  j["footfall_track_ms_p50"] = p50(r.track_ms);
  j["footfall_frame_ms_p50"] = p50(r.frame_ms);
  j["footfall_height_rmse_m"] = r.height.rmse_m;
  j["footfall_height_mean_m"] = r.height.mean_m;
  j["footfall_height_p95_m"] = r.height.p95_abs_m;
  j["footfall_height_coverage"] = r.height.coverage;
  j["footfall_volume_memory_mb"] = r.volume_memory_mb;
  j["footfall_simd"] = r.simd;
  j["peak_memory_mb"] = peakMemoryMb();
  j["load_average"] = loadAverage();
  return j;
}

}  // namespace footfall::fusion
