#include "footfall/fusion/raycast.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>

#include "floor_to_int.hpp"
#include "ray_march.hpp"

namespace footfall::fusion {

RaycastOptions RaycastOptions::fromConfig(const FusionConfig& config) {
  RaycastOptions o;
  o.min_depth_m = config.min_depth_m;
  o.max_depth_m = config.max_depth_m;
  o.min_weight = config.min_weight;
  o.min_observations = config.min_observations;
  o.unknown_step_m = std::max(0.5 * config.truncation_m, config.voxel_size_m);
  o.simd = config.simd;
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
bool clipToBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double& t0,
               double& t1) {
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
/// indices are window-relative and never negative inside the window. Voxels are addressed
/// through the volume's per-axis tables (TsdfVolume::AxisAddressing).
struct MarchGrid {
  const Voxel* voxels;
  const std::int32_t *vx, *vy, *vz;  ///< per-axis voxel index parts
  const std::int32_t *bx, *by, *bz;  ///< per-axis storage block parts
  int nvx, nvy, nvz;                  ///< voxels per axis
  float vs, inv_vs;
  float min_q;
  int min_obs;
  int min_w_int;

  MarchGrid(const TsdfVolume& vol, float min_q_, int min_obs_)
      : voxels(vol.voxelData()),
        vx(vol.axisAddressing().voxel[0].data()),
        vy(vol.axisAddressing().voxel[1].data()),
        vz(vol.axisAddressing().voxel[2].data()),
        bx(vol.axisAddressing().block[0].data()),
        by(vol.axisAddressing().block[1].data()),
        bz(vol.axisAddressing().block[2].data()),
        nvx(vol.dims().x()),
        nvy(vol.dims().y()),
        nvz(vol.dims().z()),
        vs(static_cast<float>(vol.voxelSize())),
        inv_vs(static_cast<float>(1.0 / vol.voxelSize())),
        min_q(min_q_),
        min_obs(min_obs_),
        min_w_int(static_cast<int>(std::clamp(std::ceil(double(min_q_)), 1.0, 65536.0))) {}

  const Voxel& voxelRel(int x, int y, int z) const { return voxels[std::ptrdiff_t(vx[x]) + vy[y] + vz[z]]; }
  int storageBlockRel(int block_x, int block_y, int block_z) const { return bx[block_x] + by[block_y] + bz[block_z]; }
  bool insideRel(int x, int y, int z) const {
    return static_cast<unsigned>(x) < static_cast<unsigned>(nvx) && static_cast<unsigned>(y) < static_cast<unsigned>(nvy) &&
           static_cast<unsigned>(z) < static_cast<unsigned>(nvz);
  }
  /// TsdfVolume::usable with integer thresholds (weight_q is an integer: w > 0 and w >= min_q
  /// is w >= max(1, ceil(min_q))).
  bool usable(const Voxel& v) const { return (v.weight_q >= min_w_int) & (v.observations >= min_obs); }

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
    const std::ptrdiff_t x[2] = {vx[ix], vx[ix + 1]}, y[2] = {vy[iy], vy[iy + 1]}, z[2] = {vz[iz], vz[iz + 1]};
    float c[8];
    bool ok = true;
    for (int k = 0; k < 8; ++k) {
      const Voxel& v = voxels[x[k & 1] + y[(k >> 1) & 1] + z[k >> 2]];
      ok &= usable(v);
      c[k] = v.sdf_m;
    }
    if (!ok) return false;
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
    std::ptrdiff_t x[4], y[4], z[4];
    for (int i = 0; i < 4; ++i) x[i] = vx[ix - 1 + i], y[i] = vy[iy - 1 + i], z[i] = vz[iz - 1 + i];
    // f[k][j][i]: voxel (ix - 1 + i, iy - 1 + j, iz - 1 + k); only the core 2 x 2 x 2 and the
    // three axis arms are read.
    float f[4][4][4];
    bool ok = true;
    for (int a = 1; a <= 2; ++a)
      for (int b = 1; b <= 2; ++b) {
        for (int i = 0; i < 4; ++i) {  // core and x arm
          const Voxel& v = voxels[x[i] + y[a] + z[b]];
          ok &= usable(v);
          f[b][a][i] = v.sdf_m;
        }
        const Voxel* arm[4] = {&voxels[x[a] + y[0] + z[b]], &voxels[x[a] + y[3] + z[b]], &voxels[x[a] + y[b] + z[0]], &voxels[x[a] + y[b] + z[3]]};
        for (const Voxel* v : arm) ok &= usable(*v);
        f[b][0][a] = arm[0]->sdf_m;
        f[b][3][a] = arm[1]->sdf_m;
        f[0][b][a] = arm[2]->sdf_m;
        f[3][b][a] = arm[3]->sdf_m;
      }
    if (!ok) return false;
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
  const MarchGrid grid(volume, static_cast<float>(options.min_weight) * Voxel::kWeightScale, options.min_observations);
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
  // Camera rays (x, y, 1) are separable: x per column, y per row.
  std::vector<double> ray_x(camera.width), ray_y(camera.height);
  for (int u = 0; u < camera.width; ++u) ray_x[u] = camera.ray(u, 0).x();
  for (int v = 0; v < camera.height; ++v) ray_y[v] = camera.ray(0, v).y();

  // One ray's march, resumable: each call of step() does one iteration of the loop below, so a
  // tile's rays can be advanced in turn. A single ray is one long chain of dependent loads
  // (position -> voxel -> SDF -> next position); interleaving independent rays lets the core
  // overlap their memory latencies. Each ray still takes exactly its own sequence of steps.
  struct Ray {
    Eigen::Vector3d dir;
    Eigen::Vector3f d, inv_d;
    double ray_len;
    std::size_t idx;
    Eigen::Vector3i surface_block;  ///< last block met that is never skipped
    float t, t0, t1, prev_t, prev_sdf, no_skip_until;
    bool prev_valid, prev_tri, after_free;
  };

  // Writes the invalid result and sets the ray up; false if it cannot meet any data.
  auto start = [&](int u, int v, Ray& r) {
    const std::size_t idx = std::size_t(v) * camera.width + u;
    out.depth_m[idx] = NAN;
    out.vertex_world[idx] = nan3;
    out.normal_world[idx] = nan3;
    if (!any_data) return false;
    const Eigen::Vector3d ray_cam(ray_x[u], ray_y[v], 1.0);  // camera.ray(u, v)
    const double ray_len = ray_cam.norm();
    const Eigen::Vector3d dir = R * (ray_cam / ray_len);
    double t0d = options.min_depth_m * ray_len, t1d = options.max_depth_m * ray_len;
    if (!clipToBox(origin, dir, lo, hi, t0d, t1d)) return false;
    double t_data0 = t0d, t_data1 = t1d;
    if (!clipToBox(origin, dir, data_box_lo, data_box_hi, t_data0, t_data1)) return false;
    r.dir = dir;
    r.ray_len = ray_len;
    r.idx = idx;
    r.t0 = static_cast<float>(t0d);
    r.t1 = static_cast<float>(t_data1);
    r.d = dir.cast<float>();
    for (int a = 0; a < 3; ++a) r.inv_d[a] = std::abs(r.d[a]) < 1e-12f ? INFINITY : 1.0f / r.d[a];
    // Empty space up to the data box is crossed in one step (landing a quarter voxel inside,
    // as a block-by-block walk would).
    r.t = t_data0 > t0d ? static_cast<float>(t_data0) + 0.25f * vsf : r.t0;
    r.prev_t = 0;
    r.prev_sdf = 0;
    r.prev_valid = r.prev_tri = false;
    // Superblocks and blocks without data, and superblocks and blocks holding free space only
    // (no voxel with SDF <= 0), are crossed in one step. After free space the ray backs up two
    // voxels before the next block and walks on voxel by voxel, so a zero crossing on the block
    // boundary is not missed.
    r.after_free = false;
    r.no_skip_until = -1;
    r.surface_block = Eigen::Vector3i::Constant(-1);
    return true;
  };

  // The surface between the + sample at r.prev_t and the - sample at r.t (SDF sdf): ray
  // parameter refined linearly.
  auto crossingParameter = [&](const Ray& r, float sdf) {
    float s_prev = r.prev_sdf;
    if (!r.prev_tri) {
      const Eigen::Vector3f pp = o_rel + r.prev_t * r.d;
      float sv;
      if (grid.sample(pp.x(), pp.y(), pp.z(), sv) && sv > 0) s_prev = sv;
    }
    return r.prev_t + (r.t - r.prev_t) * s_prev / (s_prev - sdf);
  };
  // Writes the surface at ray parameter th with SDF gradient grad unless it faces away or its
  // normal is undefined.
  auto writeSurface = [&](const Ray& r, float th, const Eigen::Vector3f& grad) {
    if (grad.norm() < 1e-9f) return;
    const Eigen::Vector3f n = grad.normalized();  // points into free space
    if (n.dot(r.d) >= 0) return;  // back face
    out.depth_m[r.idx] = static_cast<float>(th / r.ray_len);
    out.vertex_world[r.idx] = (origin + static_cast<double>(th) * r.dir).cast<float>();
    out.normal_world[r.idx] = n;
  };
  auto finishCrossing = [&](const Ray& r, float sdf) {
    const float th = crossingParameter(r, sdf);
    const Eigen::Vector3f ph = o_rel + th * r.d;
    // Normal: central differences of the trilinear SDF.
    Eigen::Vector3f grad;
    if (grid.gradient(ph.x(), ph.y(), ph.z(), grad)) writeSurface(r, th, grad);
  };

  // One iteration of the march; false once the ray is finished (surface written, or none).
  auto step = [&](Ray& r) {
    float& t = r.t;
    if (!(t <= r.t1)) return false;
    const Eigen::Vector3f& d = r.d;
    const Eigen::Vector3f p = o_rel + t * d;
    const int gx = floorToInt(p.x() * grid.inv_vs), gy = floorToInt(p.y() * grid.inv_vs), gz = floorToInt(p.z() * grid.inv_vs);
    if (!grid.insideRel(gx, gy, gz)) {
      r.prev_valid = false;
      t += unknown_step;
      return true;
    }
    const Eigen::Vector3i rb(gx >> 3, gy >> 3, gz >> 3);
    // A block that may hold a surface (and whose superblock may) is never skipped, whatever
    // t: while the ray stays in it, its two summaries need not be read again.
    if (rb != r.surface_block) {
      const Eigen::Vector3i sb(rb.x() / kS, rb.y() / kS, rb.z() / kS);
      const TsdfVolume::SuperblockState super = volume.superblockState(sb.x(), sb.y(), sb.z());
      if (super == TsdfVolume::kSuperEmpty || (super == TsdfVolume::kSuperFree && t >= r.no_skip_until)) {
        r.prev_valid = false;
        r.after_free = r.after_free || super == TsdfVolume::kSuperFree;
        t = std::max(t, cellExit(o_rel, r.inv_d, sb, super_len)) + 0.25f * vsf;
        return true;
      }
      const int s = grid.storageBlockRel(rb.x(), rb.y(), rb.z());
      const float block_min = volume.storageBlockMinSdf(s);
      if (block_min > 0 && (!std::isfinite(block_min) || t >= r.no_skip_until)) {
        r.prev_valid = false;
        r.after_free = r.after_free || std::isfinite(block_min);
        t = std::max(t, cellExit(o_rel, r.inv_d, rb, block_len)) + 0.25f * vsf;
        return true;
      }
      if (super == TsdfVolume::kSuperSurface && block_min <= 0) r.surface_block = rb;
    }
    if (r.after_free) {
      r.after_free = false;
      r.no_skip_until = t + vsf;
      t = std::max(r.t0, t - 2 * vsf);
      return true;
    }
    const Voxel& vox = grid.voxelRel(gx, gy, gz);
    if (!grid.usable(vox)) {
      r.prev_valid = false;
      t += unknown_step;
      return true;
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
    if (r.prev_valid && r.prev_sdf > 0 && sdf <= 0) {
      finishCrossing(r, sdf);
      return false;
    }
    r.prev_valid = true;
    r.prev_tri = tri;
    r.prev_sdf = sdf;
    r.prev_t = t;
    t += sdf > 0 ? std::max(0.5f * vsf, 0.8f * sdf) : 0.5f * vsf;
    return true;
  };

  // Rays in 8 x 8 pixel tiles: neighbouring rays meet the same blocks, so a tile's voxels stay
  // in cache; the tile's rays march interleaved, one step each in turn.
  constexpr int kTile = 8;
  const int tiles_x = (camera.width + kTile - 1) / kTile, tiles = tiles_x * ((camera.height + kTile - 1) / kTile);
  auto work = [&](int) {
    Ray rays[kTile * kTile];
    int active[kTile * kTile];
    for (;;) {
      const int tile = next_tile.fetch_add(1, std::memory_order_relaxed);
      if (tile >= tiles) break;
      const int u0 = (tile % tiles_x) * kTile, v0 = (tile / tiles_x) * kTile;
      const int u1 = std::min(camera.width, u0 + kTile), v1 = std::min(camera.height, v0 + kTile);
      int n = 0;
      for (int v = v0; v < v1; ++v)
        for (int u = u0; u < u1; ++u)
          if (start(u, v, rays[n])) active[n] = n, ++n;
      while (n > 0)
        for (int k = 0; k < n;) {
          if (step(rays[active[k]])) ++k;
          else active[k] = active[--n];
        }
    }
  };
#if FOOTFALL_FUSION_AVX2
  // Eight rays per AVX2 register: a lane whose ray ends is refilled with the tile's next ray.
  const Eigen::Vector3i ring = volume.ringOffset(), blocks = volume.blocksPerAxis(), supers = volume.superblocksPerAxis();
  const detail::MarchVolume march_volume{volume.voxelData(), volume.superblockStateData(), volume.blockMinSdfData(),
                                         grid.nvx, grid.nvy, grid.nvz, blocks.x(), blocks.y(), blocks.z(), ring.x(), ring.y(), ring.z(),
                                         supers.x(), supers.y(), grid.vs, grid.inv_vs, grid.min_q, grid.min_obs, unknown_step,
                                         o_rel.x(), o_rel.y(), o_rel.z()};
  auto workSimd = [&](int) {
    detail::MarchLanes lanes;
    Ray rays[8];
    // Crossings wait here until eight are found, then their normals are taken on eight lanes.
    struct Crossings {
      Ray ray[8];
      float th[8];
      alignas(32) float px[8], py[8], pz[8], gx[8], gy[8], gz[8];
      int n = 0;
    } crossings;
    auto flushCrossings = [&] {
      if (crossings.n == 0) return;
      const unsigned ok = detail::gradientsAvx2(march_volume, crossings.px, crossings.py, crossings.pz, (1u << crossings.n) - 1, crossings.gx,
                                                crossings.gy, crossings.gz);
      for (int c = 0; c < crossings.n; ++c)
        if (ok >> c & 1) writeSurface(crossings.ray[c], crossings.th[c], Eigen::Vector3f(crossings.gx[c], crossings.gy[c], crossings.gz[c]));
      crossings.n = 0;
    };
    auto load = [&](int k) {
      const Ray& r = rays[k];
      lanes.t[k] = r.t, lanes.t0[k] = r.t0, lanes.t1[k] = r.t1;
      lanes.dx[k] = r.d.x(), lanes.dy[k] = r.d.y(), lanes.dz[k] = r.d.z();
      lanes.inv_dx[k] = r.inv_d.x(), lanes.inv_dy[k] = r.inv_d.y(), lanes.inv_dz[k] = r.inv_d.z();
      lanes.prev_t[k] = r.prev_t, lanes.prev_sdf[k] = r.prev_sdf, lanes.no_skip_until[k] = r.no_skip_until;
      lanes.live[k] = -1;
      lanes.prev_valid[k] = -int(r.prev_valid), lanes.prev_tri[k] = -int(r.prev_tri), lanes.after_free[k] = -int(r.after_free);
    };
    for (;;) {
      const int tile = next_tile.fetch_add(1, std::memory_order_relaxed);
      if (tile >= tiles) break;
      const int u0 = (tile % tiles_x) * kTile, v0 = (tile / tiles_x) * kTile;
      const int tw = std::min(camera.width, u0 + kTile) - u0, pixels = tw * (std::min(camera.height, v0 + kTile) - v0);
      int next = 0, live = 0;
      // Puts the tile's next ray that may meet data into lane k (or marks the lane empty).
      auto refill = [&](int k) {
        while (next < pixels) {
          const int i = next++;
          if (start(u0 + i % tw, v0 + i / tw, rays[k])) {
            load(k);
            return true;
          }
        }
        lanes.live[k] = 0;
        return false;
      };
      for (int k = 0; k < 8; ++k) live += refill(k);
      while (live > 0) {
        unsigned crossed = 0;
        unsigned finished = detail::marchLanesAvx2(march_volume, lanes, 1 << 20, crossed);
        for (; finished != 0; finished &= finished - 1) {
          const int k = __builtin_ctz(finished);
          if (crossed >> k & 1) {
            Ray& r = rays[k];
            r.t = lanes.t[k], r.prev_t = lanes.prev_t[k], r.prev_sdf = lanes.prev_sdf[k], r.prev_tri = lanes.prev_tri[k] != 0;
            const int c = crossings.n++;
            crossings.ray[c] = r;
            crossings.th[c] = crossingParameter(r, lanes.hit_sdf[k]);
            const Eigen::Vector3f ph = o_rel + crossings.th[c] * r.d;
            crossings.px[c] = ph.x(), crossings.py[c] = ph.y(), crossings.pz[c] = ph.z();
            if (crossings.n == 8) flushCrossings();
          }
          live -= !refill(k);
        }
      }
    }
    flushCrossings();
  };
  if (options.simd && detail::cpuHasAvx2()) {
    volume.workers().forEachWorker(workSimd);
    return;
  }
#endif
  volume.workers().forEachWorker(work);
}

}  // namespace footfall::fusion
