#include "footfall/fusion/heightmap_extraction.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "footfall/core/error.hpp"

namespace footfall::fusion {

Eigen::Isometry3d humanoidFromTracking(const Eigen::Isometry3d& T_HW_cam, const Eigen::Isometry3d& T_CW_cam) {
  return T_HW_cam * T_CW_cam.inverse();
}

HeightmapExtractionOptions HeightmapExtractionOptions::fromConfig(const FusionConfig& config) {
  HeightmapExtractionOptions o;
  o.resolution_m = config.heightmap_resolution_m;
  o.min_weight = config.min_weight;
  o.min_observations = config.min_observations;
  o.weight_reference_sigma_m = config.weight_reference_sigma_m;
  o.max_crossing_step_m = config.heightmap_max_crossing_step_voxels * config.voxel_size_m;
  o.min_seen_frames = config.heightmap_min_seen_frames;
  return o;
}

void HeightmapExtractor::scanColumns(const TsdfVolume& volume, const HeightmapExtractionOptions& options, int cx0, int cy0, int cx1,
                                     int cy1) {
  const Eigen::Vector3i o = volume.originVoxel();
  const Eigen::Vector3i ob = volume.originBlock();
  cx0_ = cx0;
  cy0_ = cy0;
  cw_ = std::max(0, cx1 - cx0);
  ch_ = std::max(0, cy1 - cy0);
  const std::size_t n = std::size_t(cw_) * ch_;
  z_.assign(n, NAN);
  var_.assign(n, NAN);
  obs_.assign(n, 0);
  normal_.assign(n, Eigen::Vector3f::Constant(NAN));
  if (n == 0) return;
  const float min_q = static_cast<float>(options.min_weight) * Voxel::kWeightScale;
  const int min_obs = options.min_observations;
  const float max_step = static_cast<float>(options.max_crossing_step_m);
  const std::uint32_t min_seen = static_cast<std::uint32_t>(std::max(0, options.min_seen_frames));
  if (min_seen > 0 && !volume.countsSeenColumns())
    fail(ErrorCategory::Config, "heightmap extraction: min_seen_frames = {} needs a volume that counts seen columns (fusion.heightmap_min_seen_frames > 0)", min_seen);
  const float vs = static_cast<float>(vs_);
  const float sref2 = static_cast<float>(options.weight_reference_sigma_m * options.weight_reference_sigma_m);
  constexpr int kB = TsdfVolume::kBlock;
  const int nbz = volume.blocksPerAxis().z();
  const int bx0 = cx0 / kB, bx1 = (cx1 - 1) / kB, by0 = cy0 / kB, by1 = (cy1 - 1) / kB;
  std::atomic<int> next{by0};
  column_blocks_.resize(std::size_t(volume.workers().threads()) * nbz);
  column_free_.resize(column_blocks_.size());

  auto usableAt = [&](const Eigen::Vector3i& g) -> const Voxel* {
    const Voxel* v = volume.voxel(g);
    return v && TsdfVolume::usable(*v, min_q, min_obs) ? v : nullptr;
  };

  // One block column at a time: its blocks are looked up once, then each of its voxel columns
  // is walked top-down through the blocks that hold data (a block without data, or a voxel
  // failing the gates, breaks the column), and the first + to - crossing is the top surface.
  auto work = [&](int worker) {
    const Voxel** data = column_blocks_.data() + std::size_t(worker) * nbz;
    std::uint8_t* free_only = column_free_.data() + std::size_t(worker) * nbz;
    for (;;) {
      const int by = next.fetch_add(1, std::memory_order_relaxed);
      if (by > by1) break;
      for (int bx = bx0; bx <= bx1; ++bx) {
        bool any = false;
        for (int bz = 0; bz < nbz; ++bz) {
          const int s = volume.storageBlockInWindow(ob.x() + bx, ob.y() + by, ob.z() + bz);
          data[bz] = volume.storageBlockHasData(s) ? volume.blockData(s) : nullptr;
          free_only[bz] = data[bz] && volume.storageBlockMinSdf(s) > 0;
          any = any || data[bz];
        }
        if (!any) continue;
        const int ly0 = std::max(0, cy0 - by * kB), ly1 = std::min(kB, cy1 - by * kB);
        const int lx0 = std::max(0, cx0 - bx * kB), lx1 = std::min(kB, cx1 - bx * kB);
        for (int ly = ly0; ly < ly1; ++ly)
          for (int lx = lx0; lx < lx1; ++lx) {
            const int ix = bx * kB + lx, iy = by * kB + ly;
            if (min_seen > 0 && volume.columnSeenFrames(o.x() + ix, o.y() + iy) < min_seen) continue;
            const Voxel* above = nullptr;
            bool found = false;
            for (int bz = nbz - 1; bz >= 0 && !found; --bz) {
              if (!data[bz]) {
                above = nullptr;
                continue;
              }
              const Voxel* column = data[bz] + ly * kB + lx;
              if (free_only[bz]) {
                // Free space only (every voxel with weight has SDF > 0): no crossing ends in
                // this block, and the walk leaves it with its bottom voxel above.
                above = TsdfVolume::usable(*column, min_q, min_obs) ? column : nullptr;
                continue;
              }
              for (int lz = kB - 1; lz >= 0; --lz) {
                const Voxel* v = column + lz * kB * kB;
                if (!TsdfVolume::usable(*v, min_q, min_obs)) {
                  above = nullptr;
                  continue;
                }
                if (above && above->sdf_m > 0 && v->sdf_m <= 0) {
                  // An occlusion shadow's edge: free space seen over a rim (clipped at the band)
                  // above voxels only ever seen behind that rim. A surface, even at a grazing
                  // angle (projective SDF), changes by a few voxel sizes per voxel.
                  if (max_step > 0 && above->sdf_m - v->sdf_m > max_step) {
                    above = v;
                    continue;
                  }
                  const int gz = o.z() + bz * kB + lz;
                  const float frac = above->sdf_m / (above->sdf_m - v->sdf_m);  // from the upper voxel down
                  const float z_upper = (gz + 1.5f) * vs;
                  const std::size_t idx = std::size_t(iy - cy0) * cw_ + (ix - cx0);
                  z_[idx] = z_upper - frac * vs;
                  const float W = std::min(above->weight(), v->weight());
                  var_[idx] = sref2 / W + vs * vs / 12.0f;
                  obs_[idx] = std::min(above->observations, v->observations);
                  // Normal: SDF gradient at the lower voxel, central differences where available.
                  Eigen::Vector3f grad;
                  bool ok = true;
                  const Eigen::Vector3i g(o.x() + ix, o.y() + iy, gz);
                  // Neighbours inside this block column are found from its block pointers; the
                  // general lookup is left for those across its sides.
                  auto neighbour = [&](int a, int sign) -> const Voxel* {
                    if (a == 2) {
                      const int nz = lz + sign;
                      const Voxel* b = nz >= 0 && nz < kB ? data[bz] : (bz + sign >= 0 && bz + sign < nbz ? data[bz + sign] : nullptr);
                      if (!b) return usableAt(g + Eigen::Vector3i(0, 0, sign));
                      const Voxel* q = b + (((nz + kB) % kB) * kB + ly) * kB + lx;
                      return TsdfVolume::usable(*q, min_q, min_obs) ? q : nullptr;
                    }
                    const int l = (a == 0 ? lx : ly) + sign;
                    if (l < 0 || l >= kB) return usableAt(g + (a == 0 ? Eigen::Vector3i(sign, 0, 0) : Eigen::Vector3i(0, sign, 0)));
                    const Voxel* q = v + (a == 0 ? sign : sign * kB);
                    return TsdfVolume::usable(*q, min_q, min_obs) ? q : nullptr;
                  };
                  for (int a = 0; a < 3 && ok; ++a) {
                    const Voxel* p = neighbour(a, +1);
                    const Voxel* m = neighbour(a, -1);
                    if (p && m) grad[a] = (p->sdf_m - m->sdf_m) * 0.5f;
                    else if (p) grad[a] = p->sdf_m - v->sdf_m;
                    else if (m) grad[a] = v->sdf_m - m->sdf_m;
                    else ok = false;
                  }
                  if (ok && grad.norm() > 1e-9f) normal_[idx] = grad.normalized();
                  found = true;
                  break;
                }
                above = v;
              }
            }
          }
      }
    }
  };
  volume.workers().forEachWorker(work);
}

bool HeightmapExtractor::columnAt(double x, double y, float& z, float& var, int& obs, Eigen::Vector3f& n) const {
  // Window-relative column coordinates, then relative to the scanned region.
  double gx = (x - origin_.x()) / vs_ - 0.5 - cx0_, gy = (y - origin_.y()) / vs_ - 0.5 - cy0_;
  // A cell centre on a column centre (the usual case: same lattice) must pick the same 2 x 2
  // columns whatever the rounding of its coordinates, or a window and the whole map differ.
  if (std::abs(gx - std::round(gx)) < 1e-6) gx = std::round(gx);
  if (std::abs(gy - std::round(gy)) < 1e-6) gy = std::round(gy);
  const int ix = static_cast<int>(std::lround(gx)), iy = static_cast<int>(std::lround(gy));
  if (ix < 0 || iy < 0 || ix >= cw_ || iy >= ch_) return false;
  const std::size_t nearest = std::size_t(iy) * cw_ + ix;
  const int x0 = static_cast<int>(std::floor(gx)), y0 = static_cast<int>(std::floor(gy));
  if (x0 >= 0 && y0 >= 0 && x0 + 1 < cw_ && y0 + 1 < ch_) {
    const std::size_t i00 = std::size_t(y0) * cw_ + x0, i10 = i00 + 1, i01 = i00 + cw_, i11 = i01 + 1;
    const float a = z_[i00], b = z_[i10], c = z_[i01], d = z_[i11];
    if (a == a && b == b && c == c && d == d) {
      const float lo = std::min(std::min(a, b), std::min(c, d)), hi = std::max(std::max(a, b), std::max(c, d));
      // Blend only on one surface: never across a step edge.
      if (hi - lo <= 1.5f * static_cast<float>(vs_)) {
        const float fx = static_cast<float>(gx - x0), fy = static_cast<float>(gy - y0);
        z = (1 - fy) * ((1 - fx) * a + fx * b) + fy * ((1 - fx) * c + fx * d);
        var = var_[nearest] == var_[nearest] ? var_[nearest] : std::max(std::max(var_[i00], var_[i10]), std::max(var_[i01], var_[i11]));
        obs = std::min(std::min(obs_[i00], obs_[i10]), std::min(obs_[i01], obs_[i11]));
        n = normal_[nearest];
        return true;
      }
    }
  }
  if (!(z_[nearest] == z_[nearest])) return false;
  z = z_[nearest];
  var = var_[nearest];
  obs = obs_[nearest];
  n = normal_[nearest];
  return true;
}

GridGeometry heightmapFootprint(const TsdfVolume& volume, const Eigen::Isometry3d& T_HW_CW, double resolution_m) {
  // The window's xy rectangle mapped into H:W at the window's mid height.
  const Eigen::Vector3d lo = volume.minCorner(), hi = volume.maxCorner();
  const double z_mid_cw = 0.5 * (lo.z() + hi.z());
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (int c = 0; c < 4; ++c) {
    const Eigen::Vector3d p = T_HW_CW * Eigen::Vector3d(c & 1 ? hi.x() : lo.x(), c & 2 ? hi.y() : lo.y(), z_mid_cw);
    x0 = std::min(x0, p.x());
    x1 = std::max(x1, p.x());
    y0 = std::min(y0, p.y());
    y1 = std::max(y1, p.y());
  }
  // Snapped to the resolution lattice so that an identity transform maps cells onto columns.
  const double r = resolution_m;
  return GridGeometry::covering(std::floor(x0 / r + 1e-6) * r, std::ceil(x1 / r - 1e-6) * r, std::floor(y0 / r + 1e-6) * r,
                                std::ceil(y1 / r - 1e-6) * r, r);
}

Heightmap HeightmapExtractor::extract(const TsdfVolume& volume, const Eigen::Isometry3d& T_HW_CW,
                                      const HeightmapExtractionOptions& options) {
  if (!T_HW_CW.matrix().allFinite()) fail(ErrorCategory::Input, "heightmap extraction: T_HW_CW is not finite");
  if (!(options.resolution_m > 0)) fail(ErrorCategory::Config, "heightmap extraction: resolution must be positive");
  const Eigen::Vector3i dims = volume.dims();
  nx_ = dims.x();
  ny_ = dims.y();
  vs_ = volume.voxelSize();
  origin_ = volume.minCorner().head<2>();
  const Eigen::Vector3d lo = volume.minCorner(), hi = volume.maxCorner();
  const double z_mid_cw = 0.5 * (lo.z() + hi.z());
  const Eigen::Isometry3d T_CW_HW = T_HW_CW.inverse();

  GridGeometry geometry;
  int cx0 = 0, cy0 = 0, cx1 = nx_, cy1 = ny_;
  if (options.geometry) {
    geometry = *options.geometry;
    geometry.validate();
    // Columns the grid can reach: its corners on the vertical lines of H:W, met anywhere between
    // the window's floor and ceiling and where the first guess below starts (H:W height 0),
    // mapped into C:W; plus two columns for the bilinear blend and the tilt correction.
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (int c = 0; c < 4; ++c) {
      const Eigen::Vector2d corner(c & 1 ? geometry.xMax() : geometry.xMin(), c & 2 ? geometry.yMax() : geometry.yMin());
      const Eigen::Vector3d start = T_CW_HW * Eigen::Vector3d(corner.x(), corner.y(), 0.0);
      const Eigen::Vector3d dir = T_CW_HW.linear().col(2);
      Eigen::Vector3d pts[3] = {start, start, start};
      if (std::abs(dir.z()) > 1e-9) {
        pts[1] = start + dir * ((lo.z() - start.z()) / dir.z());
        pts[2] = start + dir * ((hi.z() - start.z()) / dir.z());
      }
      for (const Eigen::Vector3d& p : pts) {
        x0 = std::min(x0, p.x());
        x1 = std::max(x1, p.x());
        y0 = std::min(y0, p.y());
        y1 = std::max(y1, p.y());
      }
    }
    constexpr int kMargin = 2;
    auto column = [&](double v, double o) { return (v - o) / vs_ - 0.5; };
    cx0 = static_cast<int>(std::clamp(std::floor(column(x0, origin_.x())) - kMargin, 0.0, double(nx_)));
    cy0 = static_cast<int>(std::clamp(std::floor(column(y0, origin_.y())) - kMargin, 0.0, double(ny_)));
    cx1 = static_cast<int>(std::clamp(std::ceil(column(x1, origin_.x())) + kMargin + 1, 0.0, double(nx_)));
    cy1 = static_cast<int>(std::clamp(std::ceil(column(y1, origin_.y())) + kMargin + 1, 0.0, double(ny_)));
  } else {
    geometry = heightmapFootprint(volume, T_HW_CW, options.resolution_m);
    geometry.validate();
  }
  scanColumns(volume, options, cx0, cy0, cx1, cy1);

  Heightmap map = Heightmap::allocate(geometry, "humanoid");
  const Eigen::Matrix3d R_HW_CW = T_HW_CW.linear();
  std::atomic<int> next_row{0};
  auto work = [&](int) {
    for (;;) {
      const int r = next_row.fetch_add(1, std::memory_order_relaxed);
      if (r >= geometry.rows) break;
      for (int c = 0; c < geometry.cols; ++c) {
        const Eigen::Vector2d cell = geometry.cellCenter(r, c);
        // Vertical line through the cell in H:W, met at the window's mid height, then corrected
        // once for the tilt between the frames so that the surface point lands in this cell.
        Eigen::Vector3d p_cw = T_CW_HW * Eigen::Vector3d(cell.x(), cell.y(), 0.0);
        p_cw.z() = z_mid_cw;
        float z, var;
        int obs;
        Eigen::Vector3f n;
        Eigen::Vector3d q;
        bool ok = false;
        for (int iter = 0; iter < 2; ++iter) {
          if (!columnAt(p_cw.x(), p_cw.y(), z, var, obs, n)) {
            ok = false;
            break;
          }
          ok = true;
          q = T_HW_CW * Eigen::Vector3d(p_cw.x(), p_cw.y(), z);
          const Eigen::Vector3d delta_h(q.x() - cell.x(), q.y() - cell.y(), 0.0);
          if (delta_h.norm() < 1e-4 * options.resolution_m) break;
          p_cw -= T_CW_HW.linear() * delta_h;
        }
        if (!ok) continue;
        map.height(r, c) = static_cast<float>(q.z());
        map.variance(r, c) = var;
        map.observations(r, c) = obs;
        if (n.allFinite()) {
          const Eigen::Vector3d nh = R_HW_CW * n.cast<double>();
          map.normal_x(r, c) = static_cast<float>(nh.x());
          map.normal_y(r, c) = static_cast<float>(nh.y());
          map.normal_z(r, c) = static_cast<float>(nh.z());
        }
      }
    }
  };
  volume.workers().forEachWorker(work);
  return map;
}

Heightmap extractHeightmap(const TsdfVolume& volume, const Eigen::Isometry3d& T_HW_CW, const HeightmapExtractionOptions& options) {
  HeightmapExtractor extractor;
  return extractor.extract(volume, T_HW_CW, options);
}

}  // namespace footfall::fusion
