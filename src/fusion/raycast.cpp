#include "footfall/fusion/raycast.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>

namespace footfall::fusion {

RaycastOptions RaycastOptions::fromConfig(const FusionConfig& config) {
  RaycastOptions o;
  o.min_depth_m = config.min_depth_m;
  o.max_depth_m = config.max_depth_m;
  o.min_weight = config.min_weight;
  o.min_observations = config.min_observations;
  o.unknown_step_m = std::max(0.5 * config.truncation_m, config.voxel_size_m);
  return o;
}

void RaycastImages::resize(const PinholeCamera& c) {
  camera = c;
  const std::size_t n = std::size_t(c.width) * c.height;
  depth_m.resize(n);
  vertex_world.resize(n);
  normal_world.resize(n);
}

int RaycastImages::validCount() const {
  int n = 0;
  for (float d : depth_m) n += d == d;
  return n;
}

namespace {

/// Ray parameter interval [t0, t1] inside the box [lo, hi]; false if the ray misses.
bool clipToBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
               double& t0, double& t1) {
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1;
}

/// Distance along the ray to the exit of the block containing p.
double blockExit(const Eigen::Vector3d& p, const Eigen::Vector3d& d, double block_len) {
  double t = INFINITY;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) continue;
    const double c = std::floor(p[a] / block_len);
    const double bound = (d[a] > 0 ? c + 1 : c) * block_len;
    t = std::min(t, (bound - p[a]) / d[a]);
  }
  return std::max(t, 0.0);
}

}  // namespace

void raycast(const TsdfVolume& volume, const PinholeCamera& camera, const Eigen::Isometry3d& T_world_camera,
             const RaycastOptions& options, RaycastImages& out) {
  camera.validate();
  out.resize(camera);
  out.T_world_camera = T_world_camera;
  const double vs = volume.voxelSize();
  const double block_len = TsdfVolume::kBlock * vs;
  const Eigen::Vector3d lo = volume.minCorner() + Eigen::Vector3d::Constant(vs), hi = volume.maxCorner() - Eigen::Vector3d::Constant(vs);
  const Eigen::Vector3d origin = T_world_camera.translation();
  const Eigen::Matrix3d R = T_world_camera.linear();
  const float min_w = static_cast<float>(options.min_weight);
  const float min_q = min_w * Voxel::kWeightScale;
  const int min_obs = options.min_observations;
  const double unknown_step = std::max(options.unknown_step_m, 0.5 * vs);
  const Eigen::Vector3f nan3 = Eigen::Vector3f::Constant(NAN);
  std::atomic<int> next_row{0};

  auto castRay = [&](int u, int v) {
    const std::size_t idx = std::size_t(v) * camera.width + u;
    out.depth_m[idx] = NAN;
    out.vertex_world[idx] = nan3;
    out.normal_world[idx] = nan3;
    const Eigen::Vector3d ray_cam = camera.ray(u, v);
    const double ray_len = ray_cam.norm();
    const Eigen::Vector3d dir = R * (ray_cam / ray_len);
    double t0 = options.min_depth_m * ray_len, t1 = options.max_depth_m * ray_len;
    if (!clipToBox(origin, dir, lo, hi, t0, t1)) return;
    double t = t0, prev_t = 0;
    float prev_sdf = 0;
    bool prev_valid = false, prev_tri = false;
    // Blocks without data, and blocks holding free space only (no voxel with SDF <= 0), are
    // crossed in one step. After free space the ray backs up two voxels before the next block
    // and walks on voxel by voxel, so a zero crossing on the block boundary is not missed.
    bool after_free = false;
    double no_skip_until = -1;
    while (t <= t1) {
      const Eigen::Vector3d p = origin + t * dir;
      const Eigen::Vector3i g = volume.voxelIndexAt(p);
      const float block_min = volume.blockMinSdf(g);
      if (block_min > 0 && (!std::isfinite(block_min) || t >= no_skip_until)) {
        prev_valid = false;
        after_free = after_free || std::isfinite(block_min);
        t += blockExit(p, dir, block_len) + 0.25 * vs;
        continue;
      }
      if (after_free) {
        after_free = false;
        no_skip_until = t + vs;
        t = std::max(t0, t - 2 * vs);
        continue;
      }
      const Voxel* vox = volume.voxel(g);
      if (!vox || !TsdfVolume::usable(*vox, min_q, min_obs)) {
        prev_valid = false;
        t += unknown_step;
        continue;
      }
      float sdf = vox->sdf_m;
      bool tri = false;
      if (std::abs(sdf) < 2.5f * vs) {
        float s;
        if (volume.sampleTrilinear(p, min_w, min_obs, s)) {
          sdf = s;
          tri = true;
        }
      }
      if (prev_valid && prev_sdf > 0 && sdf <= 0) {
        float s_prev = prev_sdf;
        if (!prev_tri) {
          float s;
          if (volume.sampleTrilinear(origin + prev_t * dir, min_w, min_obs, s) && s > 0) s_prev = s;
        }
        const double th = prev_t + (t - prev_t) * s_prev / (s_prev - sdf);
        const Eigen::Vector3d ph = origin + th * dir;
        // Normal: central differences of the trilinear SDF (points into free space).
        Eigen::Vector3d grad;
        bool ok = true;
        for (int a = 0; a < 3 && ok; ++a) {
          Eigen::Vector3d e = Eigen::Vector3d::Zero();
          e[a] = vs;
          float sp, sm;
          ok = volume.sampleTrilinear(ph + e, min_w, min_obs, sp) && volume.sampleTrilinear(ph - e, min_w, min_obs, sm);
          grad[a] = sp - sm;
        }
        if (!ok || grad.norm() < 1e-9) return;
        const Eigen::Vector3d n = grad.normalized();
        if (n.dot(dir) >= 0) return;  // back face
        out.depth_m[idx] = static_cast<float>(th / ray_len);
        out.vertex_world[idx] = ph.cast<float>();
        out.normal_world[idx] = n.cast<float>();
        return;
      }
      prev_valid = true;
      prev_tri = tri;
      prev_sdf = sdf;
      prev_t = t;
      t += sdf > 0 ? std::max(0.5 * vs, 0.8 * static_cast<double>(sdf)) : 0.5 * vs;
    }
  };

  auto work = [&](int) {
    for (;;) {
      const int v = next_row.fetch_add(1, std::memory_order_relaxed);
      if (v >= camera.height) break;
      for (int u = 0; u < camera.width; ++u) castRay(u, v);
    }
  };
  volume.workers().forEachWorker(work);
}

}  // namespace footfall::fusion
