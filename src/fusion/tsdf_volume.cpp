#include "footfall/fusion/tsdf_volume.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "footfall/core/error.hpp"
#include "footfall/fusion/rim_limit.hpp"
#include "floor_to_int.hpp"
#include "voxel_row.hpp"

namespace footfall::fusion {

namespace {

bool validDepth(float d, float dmin, float dmax) { return d >= dmin && d <= dmax; }  // false for NaN

/// Depth at sub-pixel (u, v) from the frame's pixel table (depth NaN where invalid): bilinear
/// when the four neighbours are valid and agree within `spread` (so discontinuities are never
/// blended), else the nearest pixel. NaN if invalid.
float lookupDepth(const TsdfVolume::PixelBand* px, int width, int height, float u, float v, float spread) {
  const int iu = floorToInt(u), iv = floorToInt(v);
  if (iu >= 0 && iv >= 0 && iu + 1 < width && iv + 1 < height) {
    const TsdfVolume::PixelBand* r0 = px + std::size_t(iv) * width + iu;
    const TsdfVolume::PixelBand* r1 = r0 + width;
    const float d00 = r0[0].depth_m, d10 = r0[1].depth_m, d01 = r1[0].depth_m, d11 = r1[1].depth_m;
    const float lo = std::min(std::min(d00, d10), std::min(d01, d11));
    const float hi = std::max(std::max(d00, d10), std::max(d01, d11));
    // NaN-safe: a NaN neighbour makes one of the comparisons false.
    if (d00 == d00 && d10 == d10 && d01 == d01 && d11 == d11 && hi - lo <= spread) {
      const float fu = u - iu, fv = v - iv;
      return (1 - fv) * ((1 - fu) * d00 + fu * d10) + fv * ((1 - fu) * d01 + fu * d11);
    }
  }
  // Nearest pixel, rounded as integrate() rounds it (u, v > -0.5 there).
  const int nu = static_cast<int>(u + 0.5f), nv = static_cast<int>(v + 0.5f);
  if (nu < 0 || nv < 0 || nu >= width || nv >= height) return NAN;
  return px[std::size_t(nv) * width + nu].depth_m;
}

}  // namespace

TsdfVolume::TsdfVolume(const FusionConfig& config) : config_(config), voxel_size_(config.voxel_size_m), inv_voxel_size_(1.0 / config.voxel_size_m) {
  config_.validate();
  for (int a = 0; a < 3; ++a) {
    const int voxels = static_cast<int>(std::ceil(config_.volume_size_m[a] / voxel_size_ - 1e-9));
    blocks_[a] = std::max(1, (voxels + kBlock - 1) / kBlock);
  }
  origin_block_.setZero();
  ring_offset_.setZero();
  // FusionConfig::validate caps the window at 120 M voxels, so voxel indices fit the 32-bit
  // axis tables (and the AVX2 gathers' 32-bit indices).
  updateAxisAddressing();
  voxels_.assign(std::size_t(blockCount()) * kBlockVoxels, Voxel{});
  block_has_data_.assign(blockCount(), 0);
  block_min_sdf_.assign(blockCount(), INFINITY);
  block_stamp_.assign(blockCount(), 0);
  column_seen_.assign(std::size_t(dims().x()) * dims().y(), 0u);
  column_stamp_.assign(column_seen_.size(), 0u);
  active_.reserve(blockCount());
  for (int a = 0; a < 3; ++a) super_dims_[a] = (blocks_[a] + kSuper - 1) / kSuper;
  super_state_.assign(std::size_t(super_dims_.prod()) + 3, kSuperEmpty);  // + padding, see superblockStateData()
  updateOccupancySummary();
  pool_ = std::make_unique<WorkerPool>(config_.threads);
  worker_updates_.assign(pool_->threads(), 0);
  worker_carved_.assign(pool_->threads(), 0);
  worker_valid_.assign(pool_->threads(), 0);
  worker_marked_.resize(pool_->threads());
  for (auto& m : worker_marked_) m.reserve(blockCount());
}

TsdfVolume::~TsdfVolume() = default;

std::size_t TsdfVolume::memoryBytes() const {
  return voxels_.size() * sizeof(Voxel) + block_has_data_.size() + block_min_sdf_.size() * sizeof(float) +
         block_stamp_.size() * sizeof(std::uint32_t) + (column_seen_.size() + column_stamp_.size()) * sizeof(std::uint32_t) +
         active_.capacity() * sizeof(int);
}


Eigen::Vector3i TsdfVolume::globalBlockOfStorage(int s) const {
  const Eigen::Vector3i sb(s % blocks_.x(), (s / blocks_.x()) % blocks_.y(), s / (blocks_.x() * blocks_.y()));
  Eigen::Vector3i gb;
  for (int a = 0; a < 3; ++a) gb[a] = origin_block_[a] + floorMod(sb[a] - origin_block_[a], blocks_[a]);
  return gb;
}

void TsdfVolume::clearStorageBlock(int s) {
  if (!block_has_data_[s]) return;
  std::fill_n(voxels_.begin() + std::ptrdiff_t(s) * kBlockVoxels, kBlockVoxels, Voxel{});
  block_has_data_[s] = 0;
  block_min_sdf_[s] = INFINITY;
}

void TsdfVolume::clear() {
  for (int s = 0; s < blockCount(); ++s) clearStorageBlock(s);
  std::fill(column_seen_.begin(), column_seen_.end(), 0u);
  std::fill(column_stamp_.begin(), column_stamp_.end(), 0u);
  updateOccupancySummary();
}

void TsdfVolume::updateOccupancySummary() {
  std::fill(super_state_.begin(), super_state_.end(), kSuperEmpty);
  data_lo_ = blocks_;
  data_hi_ = Eigen::Vector3i::Constant(-1);
  for (int bz = 0; bz < blocks_.z(); ++bz)
    for (int by = 0; by < blocks_.y(); ++by)
      for (int bx = 0; bx < blocks_.x(); ++bx) {
        const int s = storageBlockInWindow(origin_block_.x() + bx, origin_block_.y() + by, origin_block_.z() + bz);
        if (!block_has_data_[s]) continue;
        std::uint8_t& state = super_state_[(std::size_t(bz / kSuper) * super_dims_.y() + by / kSuper) * super_dims_.x() + bx / kSuper];
        state = std::max<std::uint8_t>(state, block_min_sdf_[s] > 0 ? kSuperFree : kSuperSurface);
        const Eigen::Vector3i b(bx, by, bz);
        data_lo_ = data_lo_.cwiseMin(b);
        data_hi_ = data_hi_.cwiseMax(b);
      }
}

void TsdfVolume::moveTo(const Eigen::Vector3i& origin_voxel) {
  Eigen::Vector3i nb;
  for (int a = 0; a < 3; ++a) nb[a] = floorDiv(origin_voxel[a], kBlock);
  if (nb == origin_block_) return;
  // A storage slot keeps its content only if it maps to the same global block in both windows.
  for (int s = 0; s < blockCount(); ++s) {
    if (!block_has_data_[s]) continue;
    const Eigen::Vector3i old_gb = globalBlockOfStorage(s);
    bool inside = true;
    for (int a = 0; a < 3; ++a) inside = inside && old_gb[a] >= nb[a] && old_gb[a] < nb[a] + blocks_[a];
    if (!inside) clearStorageBlock(s);
  }
  // Columns whose ring slot now stands for another global column start unseen.
  const int nx = dims().x(), ny = dims().y();
  const int ox = origin_block_.x() * kBlock, oy = origin_block_.y() * kBlock, nox = nb.x() * kBlock, noy = nb.y() * kBlock;
  if (ox != nox || oy != noy)
    for (int sy = 0; sy < ny; ++sy) {
      const bool keep_y = oy + floorModPos(sy - oy, ny) == noy + floorModPos(sy - noy, ny);
      for (int sx = 0; sx < nx; ++sx) {
        if (keep_y && ox + floorModPos(sx - ox, nx) == nox + floorModPos(sx - nox, nx)) continue;
        const std::size_t slot = std::size_t(sy) * nx + sx;
        column_seen_[slot] = 0;
        column_stamp_[slot] = 0;
      }
    }
  origin_block_ = nb;
  for (int a = 0; a < 3; ++a) ring_offset_[a] = floorMod(nb[a], blocks_[a]);
  updateAxisAddressing();
  updateOccupancySummary();
}

void TsdfVolume::updateAxisAddressing() {
  // Storage block (sz * BY + sy) * BX + sx with s = (window-relative block + ring offset) mod
  // blocks, and voxel offset ((z & 7) * 8 + (y & 7)) * 8 + (x & 7) inside it: both sums of one
  // term per axis.
  const std::int32_t block_stride[3] = {1, blocks_.x(), blocks_.x() * blocks_.y()};
  const std::int32_t voxel_stride[3] = {1, kBlock, kBlock * kBlock};
  for (int a = 0; a < 3; ++a) {
    auto& block = axis_addressing_.block[a];
    auto& voxel = axis_addressing_.voxel[a];
    block.resize(blocks_[a]);
    voxel.resize(std::size_t(blocks_[a]) * kBlock);
    for (int b = 0; b < blocks_[a]; ++b) {
      int slot = b + ring_offset_[a];
      if (slot >= blocks_[a]) slot -= blocks_[a];
      block[b] = slot * block_stride[a];
      for (int i = 0; i < kBlock; ++i) voxel[std::size_t(b) * kBlock + i] = block[b] * kBlockVoxels + i * voxel_stride[a];
    }
  }
}

void TsdfVolume::centreOn(const Eigen::Vector3d& c) {
  Eigen::Vector3i origin;
  for (int a = 0; a < 3; ++a) {
    const double half = 0.5 * blocks_[a] * kBlock * voxel_size_;
    origin[a] = static_cast<int>(std::lround((c[a] - half) / (kBlock * voxel_size_))) * kBlock;
  }
  moveTo(origin);
}







bool TsdfVolume::sampleTrilinear(const Eigen::Vector3d& p, float min_weight, int min_observations, float& sdf,
                                 float* weight) const {
  const Eigen::Vector3d g = p / voxel_size_ - Eigen::Vector3d::Constant(0.5);
  const Eigen::Vector3d f = g.array().floor();
  const Eigen::Vector3i i0 = f.cast<int>();
  const Eigen::Vector3d t = g - f;
  const float min_q = min_weight * Voxel::kWeightScale;
  double acc = 0, wacc = 0;
  // Fast path: all eight neighbours in one block (7/8 of the lattice per axis).
  const Eigen::Vector3i gb(i0.x() >> 3, i0.y() >> 3, i0.z() >> 3);  // floor division by kBlock = 8
  const Eigen::Vector3i l = i0 - gb * kBlock;
  if (l.x() < kBlock - 1 && l.y() < kBlock - 1 && l.z() < kBlock - 1) {
    bool inside = true;
    for (int a = 0; a < 3; ++a) inside = inside && gb[a] >= origin_block_[a] && gb[a] < origin_block_[a] + blocks_[a];
    if (!inside) return false;
    const Voxel* base = voxels_.data() + std::size_t(storageBlockInWindow(gb.x(), gb.y(), gb.z())) * kBlockVoxels + (l.z() * kBlock + l.y()) * kBlock + l.x();
    for (int c = 0; c < 8; ++c) {
      const int ox = c & 1, oy = (c >> 1) & 1, oz = (c >> 2) & 1;
      const Voxel& v = base[(oz * kBlock + oy) * kBlock + ox];
      if (!usable(v, min_q, min_observations)) return false;
      const double w = (ox ? t.x() : 1 - t.x()) * (oy ? t.y() : 1 - t.y()) * (oz ? t.z() : 1 - t.z());
      acc += w * v.sdf_m;
      wacc += w * v.weight();
    }
    sdf = static_cast<float>(acc);
    if (weight) *weight = static_cast<float>(wacc);
    return true;
  }
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3i o(c & 1, (c >> 1) & 1, (c >> 2) & 1);
    const Voxel* v = voxel(i0 + o);
    if (!v || !usable(*v, min_q, min_observations)) return false;
    const double w = (o.x() ? t.x() : 1 - t.x()) * (o.y() ? t.y() : 1 - t.y()) * (o.z() ? t.z() : 1 - t.z());
    acc += w * v->sdf_m;
    wacc += w * v->weight();
  }
  sdf = static_cast<float>(acc);
  if (weight) *weight = static_cast<float>(wacc);
  return true;
}

std::int64_t TsdfVolume::countObserved() const {
  std::int64_t n = 0;
  for (const Voxel& v : voxels_) n += v.weight_q > 0;
  return n;
}

// Visits every block the segment a->b passes through (Amanatides-Woo traversal on the block grid).
// a and b are in block units (world coordinates / block length).
void TsdfVolume::markBlocksAlong(const Eigen::Vector3d& pa, const Eigen::Vector3d& pb, std::vector<int>& list) {
  Eigen::Vector3i cell(floorToInt(pa.x()), floorToInt(pa.y()), floorToInt(pa.z()));
  const Eigen::Vector3i end(floorToInt(pb.x()), floorToInt(pb.y()), floorToInt(pb.z()));
  if (cell == end) {  // the usual case: the band lies inside one block
    markBlock(cell, list);
    return;
  }
  const Eigen::Vector3d d = pb - pa;
  Eigen::Vector3i step;
  Eigen::Vector3d t_max, t_delta;
  for (int k = 0; k < 3; ++k) {
    if (d[k] > 0) {
      step[k] = 1;
      t_max[k] = (cell[k] + 1 - pa[k]) / d[k];
      t_delta[k] = 1.0 / d[k];
    } else if (d[k] < 0) {
      step[k] = -1;
      t_max[k] = (pa[k] - cell[k]) / -d[k];
      t_delta[k] = -1.0 / d[k];
    } else {
      step[k] = 0;
      t_max[k] = t_delta[k] = INFINITY;
    }
  }
  const int max_steps = (end - cell).cwiseAbs().sum() + 1;
  for (int i = 0; i < max_steps; ++i) {
    markBlock(cell, list);
    if (cell == end) break;
    int k = 0;
    if (t_max[1] < t_max[k]) k = 1;
    if (t_max[2] < t_max[k]) k = 2;
    if (t_max[k] > 1.0) break;
    cell[k] += step[k];
    t_max[k] += t_delta[k];
  }
}

// Free-space carving only changes voxels that already hold weight and lie in front of the
// observed surface. Rather than walking every pixel ray from the camera to the surface, each
// block with data is tested once: it can hold such a voxel only if it is in front of the camera,
// its image footprint (corners projected, grown by the one pixel bilinear depth lookup reaches)
// meets the image, and its nearest corner is closer than the farthest valid depth under that
// footprint. The per-voxel test in integrate() then decides exactly; this only bounds the work.
void TsdfVolume::markCarvingCandidates(const FusionFrame& frame, const Eigen::Isometry3d& T_world_camera, float dmin) {
  const PinholeCamera& cam = frame.camera;
  const Eigen::Isometry3d T_cw = T_world_camera.inverse();
  const Eigen::Matrix3d Rcw = T_cw.linear();
  const double bl = kBlock * voxel_size_;
  const Eigen::Vector3d ex = Rcw.col(0) * bl, ey = Rcw.col(1) * bl, ez = Rcw.col(2) * bl;
  const int n = blockCount();
  for (int s = 0; s < n; ++s) {
    if (!block_has_data_[s] || block_stamp_[s] == stamp_) continue;
    const Eigen::Vector3d c0 = T_cw * (globalBlockOfStorage(s).cast<double>() * bl);
    double z_near = INFINITY, z_far = -INFINITY;
    double u0 = INFINITY, u1 = -INFINITY, v0 = INFINITY, v1 = -INFINITY;
    bool unbounded = false;
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d p = c0 + ((c & 1) ? ex : Eigen::Vector3d::Zero()) + ((c & 2) ? ey : Eigen::Vector3d::Zero()) +
                                ((c & 4) ? ez : Eigen::Vector3d::Zero());
      z_near = std::min(z_near, p.z());
      z_far = std::max(z_far, p.z());
      if (p.z() < dmin) {
        unbounded = true;  // a corner behind the near plane: the footprint is not bounded by the corners
        continue;
      }
      const double u = cam.fx * p.x() / p.z() + cam.cx, v = cam.fy * p.y() / p.z() + cam.cy;
      u0 = std::min(u0, u);
      u1 = std::max(u1, u);
      v0 = std::min(v0, v);
      v1 = std::max(v1, v);
    }
    if (z_far < dmin) continue;
    int iu0 = 0, iu1 = cam.width - 1, iv0 = 0, iv1 = cam.height - 1;
    if (!unbounded) {
      if (u1 < -1.5 || v1 < -1.5 || u0 > cam.width + 0.5 || v0 > cam.height + 0.5) continue;
      iu0 = std::max(0, static_cast<int>(std::floor(u0)) - 1);
      iv0 = std::max(0, static_cast<int>(std::floor(v0)) - 1);
      iu1 = std::min(cam.width - 1, static_cast<int>(std::ceil(u1)) + 1);
      iv1 = std::min(cam.height - 1, static_cast<int>(std::ceil(v1)) + 1);
      if (iu0 > iu1 || iv0 > iv1) continue;
    }
    float far = -INFINITY;
    for (int ty = iv0 / kTilePx; ty <= iv1 / kTilePx; ++ty)
      for (int tx = iu0 / kTilePx; tx <= iu1 / kTilePx; ++tx) far = std::max(far, tile_max_depth_[std::size_t(ty) * tiles_x_ + tx]);
    if (z_near < far) {
      block_stamp_[s] = stamp_;
      active_.push_back(s);
    }
  }
}

void TsdfVolume::markSeenColumns(const FusionFrame& frame, const Eigen::Isometry3d& T_world_camera, float dmin, float dmax) {
  if (++seen_frame_ == 0) {  // wrapped: no column may look counted already
    std::fill(column_stamp_.begin(), column_stamp_.end(), 0u);
    seen_frame_ = 1;
  }
  const std::uint32_t frame_id = seen_frame_;
  const PinholeCamera& cam = frame.camera;
  const int nx = dims().x(), ny = dims().y();
  const int gx0 = origin_block_.x() * kBlock, gy0 = origin_block_.y() * kBlock;
  const Eigen::Matrix3d R = T_world_camera.linear();
  const Eigen::Vector3d C = T_world_camera.translation();
  const double inv_fx = 1.0 / cam.fx, inv_fy = 1.0 / cam.fy;
  constexpr int kStride = 2;  // every second pixel; the footprint below covers the gaps
  const int rows = (cam.height + kStride - 1) / kStride;
  std::atomic<int> next{0};
  auto work = [&](int) {
    for (;;) {
      const int row = next.fetch_add(1, std::memory_order_relaxed);
      if (row >= rows) break;
      const int v = row * kStride;
      const float* drow = frame.depth_m.row(v);
      const Eigen::Vector3d ray_row = R * Eigen::Vector3d(-cam.cx * inv_fx, (v - cam.cy) * inv_fy, 1.0);
      for (int u = 0; u < cam.width; u += kStride) {
        const float d = drow[u];
        if (!validDepth(d, dmin, dmax)) continue;
        const Eigen::Vector3d ray = ray_row + R.col(0) * (u * inv_fx);
        const Eigen::Vector3d p = C + static_cast<double>(d) * ray;
        // Half the sampled pixel's footprint on level ground (stretched along the ground by the
        // ray's elevation), in voxels: far pixels cover several columns.
        const double sin_elev = std::max(0.3, -ray.z() / ray.norm());
        const int reach = std::min(2, static_cast<int>(0.5 * kStride * d * inv_fx / sin_elev * inv_voxel_size_));
        const int cx = static_cast<int>(std::floor(p.x() * inv_voxel_size_)), cy = static_cast<int>(std::floor(p.y() * inv_voxel_size_));
        for (int gy = cy - reach; gy <= cy + reach; ++gy) {
          if (gy < gy0 || gy >= gy0 + ny) continue;
          for (int gx = cx - reach; gx <= cx + reach; ++gx) {
            if (gx < gx0 || gx >= gx0 + nx) continue;
            const std::size_t slot = columnSlot(gx, gy);
            if (std::atomic_ref<std::uint32_t>(column_stamp_[slot]).exchange(frame_id, std::memory_order_relaxed) != frame_id)
              std::atomic_ref<std::uint32_t>(column_seen_[slot]).fetch_add(1, std::memory_order_relaxed);
          }
        }
      }
    }
  };
  pool_->forEachWorker(work);
}

bool TsdfVolume::usesSimd() const { return config_.simd && detail::cpuHasAvx2(); }

IntegrationStats TsdfVolume::integrate(const FusionFrame& frame, const Eigen::Isometry3d& T_world_camera) {
  frame.validate();
  if (!T_world_camera.matrix().allFinite()) fail(ErrorCategory::Input, "TSDF integration: camera pose is not finite");
  IntegrationStats stats;
  const PinholeCamera& cam = frame.camera;
  const float dmin = static_cast<float>(std::max(config_.min_depth_m, 1e-3));
  const float dmax = static_cast<float>(config_.max_depth_m);
  const float trunc = static_cast<float>(config_.truncation_m);
  const float sigma_scale = static_cast<float>(config_.truncation_sigma_scale);
  const bool has_sigma = !frame.sigma_m.empty();
  const float default_sigma = static_cast<float>(frame.default_sigma_m);
  const bool carve = config_.carve_free_space;

  // 0. Tile summary of the depth image (farthest valid depth per tile) and the frame's farthest
  //    valid depth, which sets the pixel stride of step 1.
  tiles_x_ = (cam.width + kTilePx - 1) / kTilePx;
  tiles_y_ = (cam.height + kTilePx - 1) / kTilePx;
  if (tile_max_depth_.size() != std::size_t(tiles_x_) * tiles_y_) tile_max_depth_.assign(std::size_t(tiles_x_) * tiles_y_, -INFINITY);
  std::fill(tile_max_depth_.begin(), tile_max_depth_.end(), -INFINITY);
  float frame_far = -INFINITY;
  for (int v = 0; v < cam.height; ++v) {
    const float* drow = frame.depth_m.row(v);
    float* trow = tile_max_depth_.data() + std::size_t(v / kTilePx) * tiles_x_;
    for (int u0 = 0; u0 < cam.width; u0 += kTilePx) {
      float m = trow[u0 / kTilePx];
      const int u1 = std::min(cam.width, u0 + kTilePx);
      for (int u = u0; u < u1; ++u)
        if (validDepth(drow[u], dmin, dmax)) m = std::max(m, drow[u]);
      trow[u0 / kTilePx] = m;
    }
  }
  for (float m : tile_max_depth_) frame_far = std::max(frame_far, m);
  const bool rim_limit = config_.rim_behind_factor > 0;
  if (rim_limit) {
    RimLimitParams rim;
    rim.min_depth_m = dmin;
    rim.max_depth_m = dmax;
    rim.truncation_m = trunc;
    rim.sigma_scale = sigma_scale;
    rim.default_sigma_m = default_sigma;
    rim.factor = static_cast<float>(config_.rim_behind_factor);
    rim.max_gap_px = config_.rim_jump_gap_px;
    rim.min_limit_m = static_cast<float>(voxel_size_);
    rimBehindLimits(frame, rim, behind_limit_, rim_distance_px_);
  }
  const float* behind_limit = rim_limit ? behind_limit_.data() : nullptr;

  // 1. Blocks to visit: those holding the truncation band of a (sub-sampled) pixel ray, and,
  //    for carving, blocks with data in front of the observed surface. The pixel stride keeps
  //    neighbouring rays less than half a block apart at the frame's farthest depth.
  ++stamp_;
  if (stamp_ == 0) {  // wrapped: reset stamps so no block looks already marked
    std::fill(block_stamp_.begin(), block_stamp_.end(), 0u);
    stamp_ = 1;
  }
  active_.clear();
  const double block_len = kBlock * voxel_size_;
  const double far_for_stride = std::isfinite(frame_far) ? frame_far : dmax;
  const int stride = std::clamp(static_cast<int>(0.5 * block_len * std::min(cam.fx, cam.fy) / far_for_stride), 1, 8);
  const Eigen::Vector3d C = T_world_camera.translation();
  const Eigen::Matrix3d R = T_world_camera.linear();
  const double inv_fx = 1.0 / cam.fx, inv_fy = 1.0 / cam.fy, inv_block_len = 1.0 / block_len;
  const Eigen::Vector3d C_b = C * inv_block_len;
  const int strided_rows = (cam.height + stride - 1) / stride;
  std::atomic<int> next_row{0};
  auto mark = [&](int worker) {
    std::vector<int>& list = worker_marked_[worker];
    list.clear();
    int valid = 0;
    for (;;) {
      const int row = next_row.fetch_add(1, std::memory_order_relaxed);
      if (row >= strided_rows) break;
      const int v = row * stride;
      const float* drow = frame.depth_m.row(v);
      const Eigen::Vector3d ray_row = R * Eigen::Vector3d(-cam.cx * inv_fx, (v - cam.cy) * inv_fy, 1.0);
      for (int u = 0; u < cam.width; u += stride) {
        const float d = drow[u];
        if (!validDepth(d, dmin, dmax)) continue;
        ++valid;
        const float sigma = has_sigma ? frame.sigma_m(u, v) : default_sigma;
        const double band = std::max(trunc, sigma_scale * (std::isfinite(sigma) ? sigma : default_sigma));
        const Eigen::Vector3d ray = ray_row + R.col(0) * (u * inv_fx);  // R * camera ray, z-depth 1
        const double band_z = band / ray.norm();
        const double z_lo = std::max<double>(d - band_z, dmin), z_hi = d + band_z;
        const Eigen::Vector3d ray_b = ray * inv_block_len;
        markBlocksAlong(C_b + z_lo * ray_b, C_b + z_hi * ray_b, list);
      }
    }
    worker_valid_[worker] = valid;
  };
  pool_->forEachWorker(mark);
  for (int w = 0; w < pool_->threads(); ++w) {
    stats.valid_pixels += worker_valid_[w];
    active_.insert(active_.end(), worker_marked_[w].begin(), worker_marked_[w].end());
  }
  if (carve) markCarvingCandidates(frame, T_world_camera, dmin);
  stats.active_blocks = static_cast<int>(active_.size());

  // 2. Voxel-centric projective update of the marked blocks, blocks handed out dynamically.
  //    First the per-pixel table (depth, band, weight, rim limit), in parallel row bands.
  const float sref2 = static_cast<float>(config_.weight_reference_sigma_m * config_.weight_reference_sigma_m);
  const float max_w = static_cast<float>(config_.max_weight);
  pixels_.resize(std::size_t(cam.width) * cam.height);
  pixel_depth_.resize(pixels_.size());
  pixel_sigma_.resize(pixels_.size());
  {
    std::atomic<int> next_px_row{0};
    auto fill = [&](int) {
      for (;;) {
        const int v = next_px_row.fetch_add(1, std::memory_order_relaxed);
        if (v >= cam.height) break;
        const float* drow = frame.depth_m.row(v);
        const float* srow = has_sigma ? frame.sigma_m.row(v) : nullptr;
        PixelBand* out = pixels_.data() + std::size_t(v) * cam.width;
        float* depth_out = pixel_depth_.data() + std::size_t(v) * cam.width;
        float* sigma_out = pixel_sigma_.data() + std::size_t(v) * cam.width;
        for (int u = 0; u < cam.width; ++u) {
          float sigma = srow ? srow[u] : default_sigma;
          if (!(sigma > 0) || !std::isfinite(sigma)) sigma = default_sigma;
          out[u].depth_m = validDepth(drow[u], dmin, dmax) ? drow[u] : NAN;
          depth_out[u] = out[u].depth_m;
          sigma_out[u] = sigma;
          out[u].band_m = std::max(trunc, sigma_scale * sigma);
          out[u].weight = std::clamp(sref2 / (sigma * sigma), 1.0f / Voxel::kWeightScale, max_w);
          out[u].behind_limit_m = behind_limit ? behind_limit[std::size_t(v) * cam.width + u] : INFINITY;
        }
      }
    };
    pool_->forEachWorker(fill);
  }
  const Eigen::Isometry3f T_cw = T_world_camera.inverse().cast<float>();
  const Eigen::Matrix3f Rcw = T_cw.linear();
  const Eigen::Vector3f tcw = T_cw.translation();
  const float fx = cam.fx, fy = cam.fy, cx = cam.cx, cy = cam.cy;
  const float vs = static_cast<float>(voxel_size_);
  const float u_hi = cam.width - 0.5f, v_hi = cam.height - 0.5f;
  const PixelBand* pixels = pixels_.data();
  const int width = cam.width, height = cam.height;
  const bool use_avx2 = usesSimd();
#if FOOTFALL_FUSION_AVX2
  const detail::RowUpdateParams row_params{pixel_depth_.data(), pixel_sigma_.data(), behind_limit, width, height, carve, max_w, trunc,
                                           sigma_scale, sref2, fx, fy, cx, cy, dmin, u_hi, v_hi};
#endif
  std::atomic<int> next{0};
  std::fill(worker_updates_.begin(), worker_updates_.end(), 0);
  std::fill(worker_carved_.begin(), worker_carved_.end(), 0);
  auto work = [&](int worker) {
    std::int64_t updated = 0, carved = 0;
    for (;;) {
      const int idx = next.fetch_add(1, std::memory_order_relaxed);
      if (idx >= static_cast<int>(active_.size())) break;
      const int s = active_[idx];
      const Eigen::Vector3i gb = globalBlockOfStorage(s);
      Voxel* block = voxels_.data() + std::size_t(s) * kBlockVoxels;
      bool any = block_has_data_[s] != 0;
      const std::int64_t updated_before = updated;
      const Eigen::Vector3f dx = Rcw.col(0) * vs;
#if FOOTFALL_FUSION_AVX2
      if (use_avx2) {
        for (int lz = 0; lz < kBlock; ++lz)
          for (int ly = 0; ly < kBlock; ly += 2) {
            const Eigen::Vector3f p0 = ((gb * kBlock + Eigen::Vector3i(0, ly, lz)).cast<float>().array() + 0.5f).matrix() * vs;
            const Eigen::Vector3f p1 = ((gb * kBlock + Eigen::Vector3i(0, ly + 1, lz)).cast<float>().array() + 0.5f).matrix() * vs;
            Voxel* row = block + (lz * kBlock + ly) * kBlock;
            const int n = detail::updateRowPairAvx2(row_params, Rcw * p0 + tcw, Rcw * p1 + tcw, dx, row, row + kBlock, carved);
            updated += n;
            any |= n > 0;
          }
      }
#endif
      for (int lz = 0; lz < kBlock && !use_avx2; ++lz)
        for (int ly = 0; ly < kBlock; ++ly) {
          const Eigen::Vector3f p0 = ((gb * kBlock + Eigen::Vector3i(0, ly, lz)).cast<float>().array() + 0.5f).matrix() * vs;
          // The row's eight voxels: camera coordinates by one running sum (as the AVX2 kernel
          // does, two rows at a time, above), projection, then a visit one by one; pixel = -1
          // where a voxel is behind the camera or off the image.
          Voxel* row = block + (lz * kBlock + ly) * kBlock;
          float X[kBlock], Y[kBlock], Z[kBlock], XN[kBlock], YN[kBlock], U[kBlock], V[kBlock];
          int pixel[kBlock];
          {
            Eigen::Vector3f pc = Rcw * p0 + tcw;
            for (int lx = 0; lx < kBlock; ++lx, pc += dx) X[lx] = pc.x(), Y[lx] = pc.y(), Z[lx] = pc.z();
          }
          for (int lx = 0; lx < kBlock; ++lx) {
            const float iz = 1.0f / Z[lx];
            const float xn = X[lx] * iz, yn = Y[lx] * iz;
            const float u = fx * xn + cx, v = fy * yn + cy;
            const int in = (Z[lx] >= dmin) & (u > -0.5f) & (v > -0.5f) & (u < u_hi) & (v < v_hi);  // no branches
            XN[lx] = xn, YN[lx] = yn, U[lx] = u, V[lx] = v;
            // Clamped (NaN -> 0) so that the conversion is defined for the lanes that are out.
            const int nu = static_cast<int>(std::min(u_hi, std::max(0.0f, u)) + 0.5f), nv = static_cast<int>(std::min(v_hi, std::max(0.0f, v)) + 0.5f);
            pixel[lx] = in * (nv * width + nu + 1) - 1;
          }
          for (int lx = 0; lx < kBlock; ++lx) {
            if (pixel[lx] < 0) continue;
            const float xn = XN[lx], yn = YN[lx], u = U[lx], v = V[lx];
            const Eigen::Vector3f pc(X[lx], Y[lx], Z[lx]);
            // The nearest pixel decides most voxels without the bilinear lookup: the lookup
            // returns a depth within `band` of it (it is the nearest pixel itself when it cannot
            // blend), so a voxel more than 2 bands behind it is occluded and one more than
            // 2 bands in front of it is free space, sdf = (d - z) * lambda > band with lambda >= 1.
            const PixelBand& pb = pixels[pixel[lx]];
            const float d0 = pb.depth_m;
            if (!(d0 == d0)) continue;
            const float band = pb.band_m;
            const float dz0 = d0 - pc.z();
            if (dz0 < -2 * band) continue;
            Voxel& vox = row[lx];
            float sdf;
            if (dz0 > 2 * band) {
              if (!carve || vox.weight_q == 0) continue;
              sdf = band;  // free space in front of the surface: erase what has moved away
              ++carved;
            } else {
              const float d = lookupDepth(pixels, width, height, u, v, band);
              if (!(d == d)) continue;
              const float lambda = std::sqrt(1.0f + xn * xn + yn * yn);
              sdf = (d - pc.z()) * lambda;
              if (sdf < -band) continue;  // occluded: behind the band
              if (sdf < -pb.behind_limit_m) continue;  // past a rim: the shadow
              if (sdf > band) {
                if (!carve || vox.weight_q == 0) continue;
                sdf = band;
                ++carved;
              } else if (vox.observations < 65535) {
                ++vox.observations;
              }
            }
            const float w = pb.weight;
            const float W = vox.weight();
            vox.sdf_m = (W * vox.sdf_m + w * sdf) / (W + w);
            vox.weight_q = static_cast<std::uint16_t>(std::min(W + w, max_w) * Voxel::kWeightScale + 0.5f);
            any = true;
            ++updated;
          }
        }
      if (updated == updated_before) continue;  // nothing changed: the block's summary holds
      block_has_data_[s] = any ? 1 : 0;
      float min_sdf = INFINITY;
#if FOOTFALL_FUSION_AVX2
      if (any && use_avx2) min_sdf = detail::blockMinSdfAvx2(block);
#endif
      if (any && !use_avx2) {
        for (int k = 0; k < kBlockVoxels; ++k)
          if (block[k].weight_q > 0) min_sdf = std::min(min_sdf, block[k].sdf_m);
      }
      block_min_sdf_[s] = min_sdf;
    }
    worker_updates_[worker] = updated;
    worker_carved_[worker] = carved;
  };
  pool_->forEachWorker(work);
  if (countsSeenColumns()) markSeenColumns(frame, T_world_camera, dmin, dmax);
  updateOccupancySummary();
  for (int w = 0; w < pool_->threads(); ++w) {
    stats.voxels_updated += worker_updates_[w];
    stats.voxels_carved += worker_carved_[w];
  }
  return stats;
}

}  // namespace footfall::fusion
