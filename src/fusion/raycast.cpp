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

  /// Voxels of window-relative spans [x0, x0 + n) per axis (n <= 9, so a span crosses at most
  /// one block boundary per axis): one block lookup per block touched, and per axis the block
  /// (0 / 1) and the offset inside it of each of the n voxels, so that a voxel is one add away.
  struct Span {
    const Voxel* base[2][2][2];
    std::uint8_t bx[9], by[9], bz[9];
    std::uint16_t ox[9], oy[9], oz[9];
    const Voxel& at(int i, int j, int k) const { return base[bz[k]][by[j]][bx[i]][oz[k] + oy[j] + ox[i]]; }
  };
  void spanBlocks(int x0, int y0, int z0, int n, Span& sp) const {
    constexpr int kB = TsdfVolume::kBlock;
    const int bx0 = x0 >> 3, by0 = y0 >> 3, bz0 = z0 >> 3;
    for (int i = 0; i < n; ++i) {
      sp.bx[i] = static_cast<std::uint8_t>(((x0 + i) >> 3) - bx0), sp.ox[i] = static_cast<std::uint16_t>((x0 + i) & 7);
      sp.by[i] = static_cast<std::uint8_t>(((y0 + i) >> 3) - by0), sp.oy[i] = static_cast<std::uint16_t>(((y0 + i) & 7) * kB);
      sp.bz[i] = static_cast<std::uint8_t>(((z0 + i) >> 3) - bz0), sp.oz[i] = static_cast<std::uint16_t>(((z0 + i) & 7) * kB * kB);
    }
    for (int bz = 0; bz <= sp.bz[n - 1]; ++bz)
      for (int by = 0; by <= sp.by[n - 1]; ++by)
        for (int bx = 0; bx <= sp.bx[n - 1]; ++bx)
          sp.base[bz][by][bx] = vol.blockData(vol.storageBlockInWindow(ob.x() + bx0 + bx, ob.y() + by0 + by, ob.z() + bz0 + bz));
  }

  /// Trilinear blend of the eight corner SDFs c[k] (k = x + 2 y + 4 z) at fractions (tx, ty, tz).
  static float blend(const float* c, float tx, float ty, float tz) {
    const float x00 = c[0] + tx * (c[1] - c[0]), x10 = c[2] + tx * (c[3] - c[2]);
    const float x01 = c[4] + tx * (c[5] - c[4]), x11 = c[6] + tx * (c[7] - c[6]);
    const float y0 = x00 + ty * (x10 - x00), y1 = x01 + ty * (x11 - x01);
    return y0 + tz * (y1 - y0);
  }

  /// Trilinear SDF at window-relative p; false if a neighbour is outside or fails the gates
  /// (same gates as TsdfVolume::sampleTrilinear).
  bool sample(float px, float py, float pz, float& sdf) const {
    const float gx = px * inv_vs - 0.5f, gy = py * inv_vs - 0.5f, gz = pz * inv_vs - 0.5f;
    const int ix = floorToInt(gx), iy = floorToInt(gy), iz = floorToInt(gz);
    if (ix < 0 || iy < 0 || iz < 0 || ix + 1 >= nvx || iy + 1 >= nvy || iz + 1 >= nvz) return false;
    float c[8];
    if ((ix & 7) < 7 && (iy & 7) < 7 && (iz & 7) < 7) {  // all eight in one block (7/8 per axis)
      const Voxel* b = voxelRel(ix, iy, iz);
      constexpr int kB = TsdfVolume::kBlock;
      const Voxel* v[8] = {b, b + 1, b + kB, b + kB + 1, b + kB * kB, b + kB * kB + 1, b + kB * kB + kB, b + kB * kB + kB + 1};
      for (int k = 0; k < 8; ++k) {
        if (!usable(*v[k])) return false;
        c[k] = v[k]->sdf_m;
      }
    } else {
      Span sp;
      spanBlocks(ix, iy, iz, 2, sp);
      for (int k = 0; k < 8; ++k) {
        const Voxel& v = sp.at(k & 1, (k >> 1) & 1, k >> 2);
        if (!usable(v)) return false;
        c[k] = v.sdf_m;
      }
    }
    sdf = blend(c, gx - ix, gy - iy, gz - iz);
    return true;
  }

  /// Central differences of the trilinear SDF one voxel either side of p along each axis (the
  /// six samples share their fractions and 32 voxels, gathered once); false if any of those
  /// voxels is outside or fails the gates, as one of the six sample() calls would.
  bool gradient(float px, float py, float pz, Eigen::Vector3f& grad) const {
    const float gx = px * inv_vs - 0.5f, gy = py * inv_vs - 0.5f, gz = pz * inv_vs - 0.5f;
    const int ix = floorToInt(gx), iy = floorToInt(gy), iz = floorToInt(gz);
    if (ix < 1 || iy < 1 || iz < 1 || ix + 2 >= nvx || iy + 2 >= nvy || iz + 2 >= nvz) return false;
    Span sp;
    spanBlocks(ix - 1, iy - 1, iz - 1, 4, sp);
    // f[k][j][i]: voxel (ix - 1 + i, iy - 1 + j, iz - 1 + k); only the core 2 x 2 x 2 and the
    // three axis arms are read.
    float f[4][4][4];
    auto take = [&](int i, int j, int k) {
      const Voxel& v = sp.at(i, j, k);
      f[k][j][i] = v.sdf_m;
      return usable(v);
    };
    for (int a = 1; a <= 2; ++a)
      for (int b = 1; b <= 2; ++b) {
        if (!take(0, a, b) || !take(1, a, b) || !take(2, a, b) || !take(3, a, b)) return false;  // core and x arm
        if (!take(a, 0, b) || !take(a, 3, b) || !take(a, b, 0) || !take(a, b, 3)) return false;  // y and z arms
      }
    // The trilinear blend is linear in its corners, so each difference of two shifted samples
    // is one blend of the corners' differences.
    float dx[8], dy[8], dz[8];
    for (int k = 0; k < 8; ++k) {
      const int i = 1 + (k & 1), j = 1 + ((k >> 1) & 1), l = 1 + (k >> 2);
      dx[k] = f[l][j][i + 1] - f[l][j][i - 1];
      dy[k] = f[l][j + 1][i] - f[l][j - 1][i];
      dz[k] = f[l + 1][j][i] - f[l - 1][j][i];
    }
    const float tx = gx - ix, ty = gy - iy, tz = gz - iz;
    grad = Eigen::Vector3f(blend(dx, tx, ty, tz), blend(dy, tx, ty, tz), blend(dz, tx, ty, tz));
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
    // Superblocks and blocks without data, and superblocks and blocks holding free space only
    // (no voxel with SDF <= 0), are crossed in one step. After free space the ray backs up two
    // voxels before the next block and walks on voxel by voxel, so a zero crossing on the block
    // boundary is not missed.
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
      const Eigen::Vector3i sb(rb.x() / kS, rb.y() / kS, rb.z() / kS);
      const TsdfVolume::SuperblockState super = volume.superblockState(sb.x(), sb.y(), sb.z());
      if (super == TsdfVolume::kSuperEmpty || (super == TsdfVolume::kSuperFree && t >= no_skip_until)) {
        prev_valid = false;
        after_free = after_free || super == TsdfVolume::kSuperFree;
        t = std::max(t, cellExit(o_rel, inv_d, sb, super_len)) + 0.25f * vsf;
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
        if (!grid.gradient(ph.x(), ph.y(), ph.z(), grad)) return;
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
