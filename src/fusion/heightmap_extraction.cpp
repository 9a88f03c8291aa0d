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
  return o;
}

void HeightmapExtractor::scanColumns(const TsdfVolume& volume, const HeightmapExtractionOptions& options) {
  const Eigen::Vector3i dims = volume.dims();
  const Eigen::Vector3i o = volume.originVoxel();
  nx_ = dims.x();
  ny_ = dims.y();
  vs_ = volume.voxelSize();
  origin_ = volume.minCorner().head<2>();
  const std::size_t n = std::size_t(nx_) * ny_;
  z_.assign(n, NAN);
  var_.assign(n, NAN);
  obs_.assign(n, 0);
  normal_.assign(n, Eigen::Vector3f::Constant(NAN));
  const float min_q = static_cast<float>(options.min_weight) * Voxel::kWeightScale;
  const int min_obs = options.min_observations;
  const float vs = static_cast<float>(vs_);
  const float sref2 = static_cast<float>(options.weight_reference_sigma_m * options.weight_reference_sigma_m);
  const int kB = TsdfVolume::kBlock;
  const int nbz = volume.blocksPerAxis().z();
  const int nbx = volume.blocksPerAxis().x(), nby = volume.blocksPerAxis().y();
  std::atomic<int> next{0};

  auto usableAt = [&](const Eigen::Vector3i& g) -> const Voxel* {
    const Voxel* v = volume.voxel(g);
    return v && TsdfVolume::usable(*v, min_q, min_obs) ? v : nullptr;
  };

  auto scanColumn = [&](int ix, int iy) {
    const int gx = o.x() + ix, gy = o.y() + iy;
    const Voxel* above = nullptr;
    int above_z = 0;
    for (int bz = nbz - 1; bz >= 0; --bz) {
      const int gz_block = o.z() + bz * kB;
      if (!volume.blockHasData(Eigen::Vector3i(gx, gy, gz_block))) {
        above = nullptr;
        continue;
      }
      for (int lz = kB - 1; lz >= 0; --lz) {
        const int gz = gz_block + lz;
        const Voxel* v = usableAt(Eigen::Vector3i(gx, gy, gz));
        if (!v) {
          above = nullptr;
          continue;
        }
        if (above && above->sdf_m > 0 && v->sdf_m <= 0) {
          const float frac = above->sdf_m / (above->sdf_m - v->sdf_m);  // from the upper voxel down
          const float z_upper = (gz + 1.5f) * vs;
          const std::size_t idx = std::size_t(iy) * nx_ + ix;
          z_[idx] = z_upper - frac * vs;
          const float W = std::min(above->weight(), v->weight());
          var_[idx] = sref2 / W + vs * vs / 12.0f;
          obs_[idx] = std::min(above->observations, v->observations);
          // Normal: SDF gradient at the lower voxel, central differences where available.
          Eigen::Vector3f grad;
          bool ok = true;
          for (int a = 0; a < 3 && ok; ++a) {
            Eigen::Vector3i e = Eigen::Vector3i::Zero();
            e[a] = 1;
            const Eigen::Vector3i g(gx, gy, gz);
            const Voxel* p = usableAt(g + e);
            const Voxel* m = usableAt(g - e);
            if (p && m) grad[a] = (p->sdf_m - m->sdf_m) * 0.5f;
            else if (p) grad[a] = p->sdf_m - v->sdf_m;
            else if (m) grad[a] = v->sdf_m - m->sdf_m;
            else ok = false;
          }
          if (ok && grad.norm() > 1e-9f) normal_[idx] = grad.normalized();
          return;
        }
        above = v;
        above_z = gz;
      }
    }
    (void)above_z;
  };

  // Columns in parallel, a row of blocks at a time; columns whose blocks are all empty cost a
  // handful of flag reads.
  auto work = [&](int) {
    for (;;) {
      const int iy = next.fetch_add(1, std::memory_order_relaxed);
      if (iy >= ny_) break;
      for (int ix = 0; ix < nx_; ++ix) scanColumn(ix, iy);
    }
  };
  (void)nbx;
  (void)nby;
  volume.workers().forEachWorker(work);
}

bool HeightmapExtractor::columnAt(double x, double y, float& z, float& var, int& obs, Eigen::Vector3f& n) const {
  const double gx = (x - origin_.x()) / vs_ - 0.5, gy = (y - origin_.y()) / vs_ - 0.5;
  const int ix = static_cast<int>(std::lround(gx)), iy = static_cast<int>(std::lround(gy));
  if (ix < 0 || iy < 0 || ix >= nx_ || iy >= ny_) return false;
  const std::size_t nearest = std::size_t(iy) * nx_ + ix;
  const int x0 = static_cast<int>(std::floor(gx)), y0 = static_cast<int>(std::floor(gy));
  if (x0 >= 0 && y0 >= 0 && x0 + 1 < nx_ && y0 + 1 < ny_) {
    const std::size_t i00 = std::size_t(y0) * nx_ + x0, i10 = i00 + 1, i01 = i00 + nx_, i11 = i01 + 1;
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

Heightmap HeightmapExtractor::extract(const TsdfVolume& volume, const Eigen::Isometry3d& T_HW_CW,
                                      const HeightmapExtractionOptions& options) {
  if (!T_HW_CW.matrix().allFinite()) fail(ErrorCategory::Input, "heightmap extraction: T_HW_CW is not finite");
  if (!(options.resolution_m > 0)) fail(ErrorCategory::Config, "heightmap extraction: resolution must be positive");
  scanColumns(volume, options);

  GridGeometry geometry;
  if (options.geometry) {
    geometry = *options.geometry;
  } else {
    // Footprint of the window's xy rectangle mapped into H:W (at the window's mid height).
    const Eigen::Vector3d lo = volume.minCorner(), hi = volume.maxCorner();
    const double zc = 0.5 * (lo.z() + hi.z());
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (int c = 0; c < 4; ++c) {
      const Eigen::Vector3d p = T_HW_CW * Eigen::Vector3d(c & 1 ? hi.x() : lo.x(), c & 2 ? hi.y() : lo.y(), zc);
      x0 = std::min(x0, p.x());
      x1 = std::max(x1, p.x());
      y0 = std::min(y0, p.y());
      y1 = std::max(y1, p.y());
    }
    // Snap to the resolution lattice so that an identity transform maps cells onto columns.
    const double r = options.resolution_m;
    geometry = GridGeometry::covering(std::floor(x0 / r + 1e-6) * r, std::ceil(x1 / r - 1e-6) * r,
                                      std::floor(y0 / r + 1e-6) * r, std::ceil(y1 / r - 1e-6) * r, r);
  }
  geometry.validate();
  Heightmap map = Heightmap::allocate(geometry, "humanoid");
  const Eigen::Isometry3d T_CW_HW = T_HW_CW.inverse();
  const Eigen::Matrix3d R_HW_CW = T_HW_CW.linear();
  const double z_mid_cw = 0.5 * (volume.minCorner().z() + volume.maxCorner().z());
  for (int r = 0; r < geometry.rows; ++r)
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
  return map;
}

Heightmap extractHeightmap(const TsdfVolume& volume, const Eigen::Isometry3d& T_HW_CW, const HeightmapExtractionOptions& options) {
  HeightmapExtractor extractor;
  return extractor.extract(volume, T_HW_CW, options);
}

}  // namespace footfall::fusion
