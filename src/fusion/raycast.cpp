#include "footfall/fusion/raycast.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "floor_to_int.hpp"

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

/// Window-relative view of the volume for the ray marcher: positions are metres from the
/// window's min corner (small numbers, so single precision keeps ~1e-7 m), voxel and block
/// indices are window-relative and never negative inside the window.
struct MarchGrid {
  const TsdfVolume& vol;
  Eigen::Vector3i ob;  ///< origin block (global)
  int nvx, nvy, nvz;   ///< voxels per axis
  float vs, inv_vs;
  float min_q;
  int min_obs;

  const Voxel* voxelRel(int x, int y, int z) const {
    const int s = vol.storageBlockInWindow(ob.x() + (x >> 3), ob.y() + (y >> 3), ob.z() + (z >> 3));
    return vol.blockData(s) + ((z & 7) * TsdfVolume::kBlock + (y & 7)) * TsdfVolume::kBlock + (x & 7);
  }
  bool insideRel(int x, int y, int z) const {
    return static_cast<unsigned>(x) < static_cast<unsigned>(nvx) && static_cast<unsigned>(y) < static_cast<unsigned>(nvy) &&
           static_cast<unsigned>(z) < static_cast<unsigned>(nvz);
  }
  bool usable(const Voxel& v) const { return TsdfVolume::usable(v, min_q, min_obs); }

  /// Trilinear SDF at window-relative p; false if a neighbour is outside or fails the gates
  /// (same gates as TsdfVolume::sampleTrilinear).
  bool sample(float px, float py, float pz, float& sdf) const {
    const float gx = px * inv_vs - 0.5f, gy = py * inv_vs - 0.5f, gz = pz * inv_vs - 0.5f;
    const int ix = floorToInt(gx), iy = floorToInt(gy), iz = floorToInt(gz);
    if (ix < 0 || iy < 0 || iz < 0 || ix + 1 >= nvx || iy + 1 >= nvy || iz + 1 >= nvz) return false;
    const Voxel* c[8];
    if ((ix & 7) < 7 && (iy & 7) < 7 && (iz & 7) < 7) {  // all eight in one block (7/8 per axis)
      const Voxel* b = voxelRel(ix, iy, iz);
      constexpr int kB = TsdfVolume::kBlock;
      c[0] = b, c[1] = b + 1, c[2] = b + kB, c[3] = b + kB + 1;
      c[4] = b + kB * kB, c[5] = c[4] + 1, c[6] = c[4] + kB, c[7] = c[6] + 1;
    } else {
      for (int k = 0; k < 8; ++k) c[k] = voxelRel(ix + (k & 1), iy + ((k >> 1) & 1), iz + ((k >> 2) & 1));
    }
    for (int k = 0; k < 8; ++k)
      if (!usable(*c[k])) return false;
    const float tx = gx - ix, ty = gy - iy, tz = gz - iz;
    const float x00 = c[0]->sdf_m + tx * (c[1]->sdf_m - c[0]->sdf_m), x10 = c[2]->sdf_m + tx * (c[3]->sdf_m - c[2]->sdf_m);
    const float x01 = c[4]->sdf_m + tx * (c[5]->sdf_m - c[4]->sdf_m), x11 = c[6]->sdf_m + tx * (c[7]->sdf_m - c[6]->sdf_m);
    const float y0 = x00 + ty * (x10 - x00), y1 = x01 + ty * (x11 - x01);
    sdf = y0 + tz * (y1 - y0);
    return true;
  }
};

/// Ray parameter at which the ray o + t d leaves the axis-aligned cell [c, c + 1) * size
/// (inv_d = 1 / d per axis, +-inf for axis-parallel rays).
float cellExit(const Eigen::Vector3f& o, const Eigen::Vector3f& inv_d, const Eigen::Vector3i& c, float size) {
  float t = INFINITY;
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(inv_d[a])) continue;
    const float bound = (inv_d[a] > 0 ? c[a] + 1 : c[a]) * size;
    t = std::min(t, (bound - o[a]) * inv_d[a]);
  }
  return t;
}

}  // namespace

void raycast(const TsdfVolume& volume, const PinholeCamera& camera, const Eigen::Isometry3d& T_world_camera,
             const RaycastOptions& options, RaycastImages& out) {
  camera.validate();
  out.resize(camera);
  out.T_world_camera = T_world_camera;
  const double vs = volume.voxelSize();
  constexpr int kB = TsdfVolume::kBlock, kS = TsdfVolume::kSuper;
  const Eigen::Vector3d window_lo = volume.minCorner();
  const Eigen::Vector3d lo = window_lo + Eigen::Vector3d::Constant(vs), hi = volume.maxCorner() - Eigen::Vector3d::Constant(vs);
  const Eigen::Vector3d origin = T_world_camera.translation();
  const Eigen::Matrix3d R = T_world_camera.linear();
  const Eigen::Vector3i dims = volume.dims();
  const MarchGrid grid{volume, volume.originBlock(), dims.x(), dims.y(), dims.z(), static_cast<float>(vs), static_cast<float>(1.0 / vs),
                       static_cast<float>(options.min_weight) * Voxel::kWeightScale, options.min_observations};
  const float vsf = static_cast<float>(vs);
  const float block_len = kB * vsf, super_len = kS * kB * vsf;
  const float unknown_step = static_cast<float>(std::max(options.unknown_step_m, 0.5 * vs));
  const Eigen::Vector3f nan3 = Eigen::Vector3f::Constant(NAN);
  const Eigen::Vector3i data_lo = volume.dataBlocksMin(), data_hi = volume.dataBlocksMax();
  const bool any_data = (data_lo.array() <= data_hi.array()).all();
  // Rays are clipped to the box of the blocks that hold data: outside it there is nothing to hit.
  const Eigen::Vector3d data_box_lo = window_lo + data_lo.cast<double>() * (kB * vs);
  const Eigen::Vector3d data_box_hi = window_lo + (data_hi + Eigen::Vector3i::Ones()).cast<double>() * (kB * vs);
  const Eigen::Vector3f o_rel = (origin - window_lo).cast<float>();
  std::atomic<int> next_tile{0};

  auto castRay = [&](int u, int v) {
    const std::size_t idx = std::size_t(v) * camera.width + u;
    out.depth_m[idx] = NAN;
    out.vertex_world[idx] = nan3;
    out.normal_world[idx] = nan3;
    if (!any_data) return;
    const Eigen::Vector3d ray_cam = camera.ray(u, v);
    const double ray_len = ray_cam.norm();
    const Eigen::Vector3d dir = R * (ray_cam / ray_len);
    double t0d = options.min_depth_m * ray_len, t1d = options.max_depth_m * ray_len;
    if (!clipToBox(origin, dir, lo, hi, t0d, t1d)) return;
    double t_data0 = t0d, t_data1 = t1d;
    if (!clipToBox(origin, dir, data_box_lo, data_box_hi, t_data0, t_data1)) return;
    const float t0 = static_cast<float>(t0d), t1 = static_cast<float>(t_data1);
    const Eigen::Vector3f d = dir.cast<float>();
    Eigen::Vector3f inv_d;
    for (int a = 0; a < 3; ++a) inv_d[a] = std::abs(d[a]) < 1e-12f ? INFINITY : 1.0f / d[a];
    // Empty space up to the data box is crossed in one step (landing a quarter voxel inside,
    // as a block-by-block walk would).
    float t = t_data0 > t0d ? static_cast<float>(t_data0) + 0.25f * vsf : t0;
    float prev_t = 0, prev_sdf = 0;
    bool prev_valid = false, prev_tri = false;
    // Superblocks and blocks without data, and blocks holding free space only (no voxel with
    // SDF <= 0), are crossed in one step. After free space the ray backs up two voxels before
    // the next block and walks on voxel by voxel, so a zero crossing on the block boundary is
    // not missed.
    bool after_free = false;
    float no_skip_until = -1;
    while (t <= t1) {
      const Eigen::Vector3f p = o_rel + t * d;
      const int gx = floorToInt(p.x() * grid.inv_vs), gy = floorToInt(p.y() * grid.inv_vs), gz = floorToInt(p.z() * grid.inv_vs);
      if (!grid.insideRel(gx, gy, gz)) {
        prev_valid = false;
        t += unknown_step;
        continue;
      }
      const Eigen::Vector3i rb(gx >> 3, gy >> 3, gz >> 3);
      if (!volume.superblockHasData(rb.x() / kS, rb.y() / kS, rb.z() / kS)) {
        prev_valid = false;
        t = std::max(t, cellExit(o_rel, inv_d, Eigen::Vector3i(rb.x() / kS, rb.y() / kS, rb.z() / kS), super_len)) + 0.25f * vsf;
        continue;
      }
      const int s = volume.storageBlockInWindow(grid.ob.x() + rb.x(), grid.ob.y() + rb.y(), grid.ob.z() + rb.z());
      const float block_min = volume.storageBlockMinSdf(s);
      if (block_min > 0 && (!std::isfinite(block_min) || t >= no_skip_until)) {
        prev_valid = false;
        after_free = after_free || std::isfinite(block_min);
        t = std::max(t, cellExit(o_rel, inv_d, rb, block_len)) + 0.25f * vsf;
        continue;
      }
      if (after_free) {
        after_free = false;
        no_skip_until = t + vsf;
        t = std::max(t0, t - 2 * vsf);
        continue;
      }
      const Voxel& vox = volume.blockData(s)[((gz & 7) * kB + (gy & 7)) * kB + (gx & 7)];
      if (!grid.usable(vox)) {
        prev_valid = false;
        t += unknown_step;
        continue;
      }
      float sdf = vox.sdf_m;
      bool tri = false;
      if (std::abs(sdf) < 2.5f * vsf) {
        float sv;
        if (grid.sample(p.x(), p.y(), p.z(), sv)) {
          sdf = sv;
          tri = true;
        }
      }
      if (prev_valid && prev_sdf > 0 && sdf <= 0) {
        float s_prev = prev_sdf;
        if (!prev_tri) {
          const Eigen::Vector3f pp = o_rel + prev_t * d;
          float sv;
          if (grid.sample(pp.x(), pp.y(), pp.z(), sv) && sv > 0) s_prev = sv;
        }
        const float th = prev_t + (t - prev_t) * s_prev / (s_prev - sdf);
        const Eigen::Vector3f ph = o_rel + th * d;
        // Normal: central differences of the trilinear SDF (points into free space).
        Eigen::Vector3f grad;
        for (int a = 0; a < 3; ++a) {
          Eigen::Vector3f e = Eigen::Vector3f::Zero();
          e[a] = vsf;
          const Eigen::Vector3f pp = ph + e, pm = ph - e;
          float sp, sm;
          if (!grid.sample(pp.x(), pp.y(), pp.z(), sp) || !grid.sample(pm.x(), pm.y(), pm.z(), sm)) return;
          grad[a] = sp - sm;
        }
        if (grad.norm() < 1e-9f) return;
        const Eigen::Vector3f n = grad.normalized();
        if (n.dot(d) >= 0) return;  // back face
        out.depth_m[idx] = static_cast<float>(th / ray_len);
        out.vertex_world[idx] = (origin + static_cast<double>(th) * dir).cast<float>();
        out.normal_world[idx] = n;
        return;
      }
      prev_valid = true;
      prev_tri = tri;
      prev_sdf = sdf;
      prev_t = t;
      t += sdf > 0 ? std::max(0.5f * vsf, 0.8f * sdf) : 0.5f * vsf;
    }
  };

  // Rays in 8 x 8 pixel tiles: neighbouring rays meet the same blocks, so a tile's voxels stay
  // in cache.
  constexpr int kTile = 8;
  const int tiles_x = (camera.width + kTile - 1) / kTile, tiles = tiles_x * ((camera.height + kTile - 1) / kTile);
  auto work = [&](int) {
    for (;;) {
      const int tile = next_tile.fetch_add(1, std::memory_order_relaxed);
      if (tile >= tiles) break;
      const int u0 = (tile % tiles_x) * kTile, v0 = (tile / tiles_x) * kTile;
      const int u1 = std::min(camera.width, u0 + kTile), v1 = std::min(camera.height, v0 + kTile);
      for (int v = v0; v < v1; ++v)
        for (int u = u0; u < u1; ++u) castRay(u, v);
    }
  };
  volume.workers().forEachWorker(work);
}

}  // namespace footfall::fusion
