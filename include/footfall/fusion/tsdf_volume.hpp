#pragma once
// Rolling, gravity-aligned TSDF volume (paper Sect. III-B, after Kintinuous). The window is a
// dense grid of 8^3-voxel blocks addressed as a ring buffer: a voxel's storage slot is its
// global integer index modulo the window size, so moving the window copies no voxel; the blocks
// that leave the window are cleared and reused for the ones that enter. Voxel (i, j, k) of the
// global lattice has its centre at ((i, j, k) + 0.5) * voxel_size in the tracking frame C:W,
// whose z axis is up.

#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "footfall/fusion/config.hpp"
#include "footfall/fusion/frame.hpp"
#include "footfall/fusion/worker_pool.hpp"

namespace footfall::fusion {

struct Voxel {
  float sdf_m = 0.0f;           ///< truncated signed distance along the ray, + in free space
  std::uint16_t weight_q = 0;   ///< accumulated weight in units of 1/256
  std::uint16_t observations = 0;  ///< frames in which the voxel was inside the truncation band

  static constexpr float kWeightScale = 256.0f;
  float weight() const { return weight_q / kWeightScale; }
};

/// Result of one integration call (for profiling and tests).
struct IntegrationStats {
  int active_blocks = 0;
  std::int64_t voxels_updated = 0;
  std::int64_t voxels_carved = 0;
  int valid_pixels = 0;
};

class TsdfVolume {
 public:
  static constexpr int kBlock = 8;
  static constexpr int kBlockVoxels = kBlock * kBlock * kBlock;

  /// What integration needs of one pixel, gathered once per frame so that a voxel reads one
  /// 16-byte record instead of three images: depth (NaN where invalid or out of range), the
  /// truncation band and the weight from the pixel's sigma, and how far behind the surface the
  /// band may reach (fusion.rim_behind_factor; +inf when off).
  struct PixelBand {
    float depth_m;
    float band_m;
    float weight;
    float behind_limit_m;
  };

  /// Allocates the window (all voxels empty) with its min corner at the lattice origin.
  explicit TsdfVolume(const FusionConfig& config);
  TsdfVolume(const TsdfVolume&) = delete;
  TsdfVolume& operator=(const TsdfVolume&) = delete;
  ~TsdfVolume();

  const FusionConfig& config() const { return config_; }
  double voxelSize() const { return voxel_size_; }
  Eigen::Vector3i dims() const { return blocks_ * kBlock; }  ///< voxels per axis (multiples of 8)
  Eigen::Vector3i originVoxel() const { return origin_block_ * kBlock; }
  Eigen::Vector3d minCorner() const { return originVoxel().cast<double>() * voxel_size_; }
  Eigen::Vector3d maxCorner() const { return (originVoxel() + dims()).cast<double>() * voxel_size_; }
  std::size_t memoryBytes() const;

  /// Moves the window so that its min corner is at `origin_voxel` rounded down to whole blocks.
  /// Blocks leaving the window are cleared; voxels in the overlap keep their values.
  void moveTo(const Eigen::Vector3i& origin_voxel);
  /// Moves the window (in whole blocks) so that its centre is as close as possible to `centre`.
  void centreOn(const Eigen::Vector3d& centre_world);
  /// Centre of the window in the world.
  Eigen::Vector3d centre() const { return 0.5 * (minCorner() + maxCorner()); }
  void clear();

  /// Projective integration of one depth frame seen from `T_world_camera` (Sect. III-B):
  /// signed distance along the ray, truncation band max(truncation_m, scale * sigma), weight
  /// (s_ref / sigma)^2 capped at max_weight, free-space carving of voxels in front of the band.
  /// Runs on config.threads threads; allocates nothing after the first call.
  IntegrationStats integrate(const FusionFrame& frame, const Eigen::Isometry3d& T_world_camera);
  /// Whether integrate() runs its AVX2 voxel kernel (config().simd and a CPU that has AVX2).
  bool usesSimd() const;

  // --- access -------------------------------------------------------------------------------
  bool containsVoxel(const Eigen::Vector3i& g) const {
    const Eigen::Vector3i rel = g - origin_block_ * kBlock;
    const Eigen::Vector3i n = blocks_ * kBlock;
    return rel.x() >= 0 && rel.y() >= 0 && rel.z() >= 0 && rel.x() < n.x() && rel.y() < n.y() && rel.z() < n.z();
  }
  /// Voxel of global lattice index g; nullptr outside the window.
  const Voxel* voxel(const Eigen::Vector3i& g) const {
    if (!containsVoxel(g)) return nullptr;
    // floor division by kBlock = 8
    return voxels_.data() + std::size_t(storageBlockInWindow(g.x() >> 3, g.y() >> 3, g.z() >> 3)) * kBlockVoxels +
           ((g.z() & 7) * kBlock + (g.y() & 7)) * kBlock + (g.x() & 7);
  }
  Voxel* voxel(const Eigen::Vector3i& g) { return const_cast<Voxel*>(static_cast<const TsdfVolume*>(this)->voxel(g)); }
  /// Global index of the voxel whose cell contains p.
  Eigen::Vector3i voxelIndexAt(const Eigen::Vector3d& p) const {
    return Eigen::Vector3i(static_cast<int>(std::floor(p.x() * inv_voxel_size_)), static_cast<int>(std::floor(p.y() * inv_voxel_size_)),
                           static_cast<int>(std::floor(p.z() * inv_voxel_size_)));
  }
  Eigen::Vector3d voxelCentre(const Eigen::Vector3i& g) const { return (g.cast<double>().array() + 0.5).matrix() * voxel_size_; }
  /// Whether the voxel passes the output gates (weight >= min_weight, observations >= min_obs).
  static bool usable(const Voxel& v, float min_weight_q, int min_observations) {
    return v.weight_q > 0 && v.weight_q >= min_weight_q && v.observations >= min_observations;
  }
  /// Trilinear interpolation of the SDF at p; false if any of the 8 neighbours is outside the
  /// window or fails the gates (the paper's minimum-weight post-processing + dynamic filter).
  bool sampleTrilinear(const Eigen::Vector3d& p, float min_weight, int min_observations, float& sdf,
                       float* weight = nullptr) const;
  /// Whether any voxel of the block containing global voxel g has weight.
  bool blockHasData(const Eigen::Vector3i& g) const {
    return containsVoxel(g) && block_has_data_[storageBlockInWindow(g.x() >> 3, g.y() >> 3, g.z() >> 3)] != 0;
  }
  /// Smallest SDF of the observed voxels of the block containing g (+inf: no data or outside).
  /// A block whose minimum is positive holds free space only: rays may cross it without
  /// sampling (the zero level set can only touch its boundary).
  float blockMinSdf(const Eigen::Vector3i& g) const {
    return containsVoxel(g) ? block_min_sdf_[storageBlockInWindow(g.x() >> 3, g.y() >> 3, g.z() >> 3)] : INFINITY;
  }
  /// Frames whose measured points fell on column (gx, gy) of the global lattice (each point marks
  /// its column and, for a pixel footprint wider than a voxel on level ground, up to 2 columns
  /// around it); 0 outside the window. Kept per column of the window and cleared with the columns
  /// that leave it. A column in an occlusion shadow gets distances from the band behind the rim
  /// that hides it, but never a measured point (FusionConfig::heightmap_min_seen_frames).
  /// Only counted when config().heightmap_min_seen_frames > 0 (it costs a pass over the pixels).
  bool countsSeenColumns() const { return config_.heightmap_min_seen_frames > 0; }
  std::uint32_t columnSeenFrames(int gx, int gy) const {
    const Eigen::Vector3i n = dims();
    const int rx = gx - origin_block_.x() * kBlock, ry = gy - origin_block_.y() * kBlock;
    if (rx < 0 || ry < 0 || rx >= n.x() || ry >= n.y()) return 0;
    return column_seen_[columnSlot(gx, gy)];
  }
  /// Number of voxels with weight > 0 (test/diagnostic; walks the whole window).
  std::int64_t countObserved() const;

  // --- coarse occupancy (for empty-space skipping), refreshed by every change of the volume ----
  /// Superblocks of kSuper^3 blocks in window-relative block coordinates (block b of the window,
  /// counted from its min corner, is in superblock b / kSuper).
  static constexpr int kSuper = 4;
  Eigen::Vector3i superblocksPerAxis() const { return super_dims_; }
  /// Whether any block of window-relative superblock (sx, sy, sz) holds data (inside the window).
  bool superblockHasData(int sx, int sy, int sz) const { return superblockState(sx, sy, sz) != kSuperEmpty; }
  /// What a ray may meet in window-relative superblock (sx, sy, sz): nothing, free space only
  /// (every block with data has a positive minimum SDF), or possibly a surface.
  enum SuperblockState : std::uint8_t { kSuperEmpty = 0, kSuperFree = 1, kSuperSurface = 2 };
  SuperblockState superblockState(int sx, int sy, int sz) const {
    return static_cast<SuperblockState>(super_state_[(std::size_t(sz) * super_dims_.y() + sy) * super_dims_.x() + sx]);
  }
  /// Window-relative block bounds [lo, hi] (inclusive) of all blocks with data; lo > hi when none.
  Eigen::Vector3i dataBlocksMin() const { return data_lo_; }
  Eigen::Vector3i dataBlocksMax() const { return data_hi_; }

  WorkerPool& workers() const { return *pool_; }

  // Storage layout helpers (public for raycast, extraction and mesh code in this module).
  int storageBlockOf(const Eigen::Vector3i& gb) const {
    return (floorModPos(gb.z(), blocks_.z()) * blocks_.y() + floorModPos(gb.y(), blocks_.y())) * blocks_.x() + floorModPos(gb.x(), blocks_.x());
  }
  /// storageBlockOf for a block known to be inside the window: the ring offset of the window's
  /// origin is cached, so the modulo becomes one conditional subtraction per axis.
  int storageBlockInWindow(int gbx, int gby, int gbz) const {
    int sx = gbx - origin_block_.x() + ring_offset_.x(), sy = gby - origin_block_.y() + ring_offset_.y(),
        sz = gbz - origin_block_.z() + ring_offset_.z();
    if (sx >= blocks_.x()) sx -= blocks_.x();
    if (sy >= blocks_.y()) sy -= blocks_.y();
    if (sz >= blocks_.z()) sz -= blocks_.z();
    return (sz * blocks_.y() + sy) * blocks_.x() + sx;
  }
  /// Whether global block (gbx, gby, gbz) lies inside the window.
  bool containsBlock(int gbx, int gby, int gbz) const {
    return static_cast<unsigned>(gbx - origin_block_.x()) < static_cast<unsigned>(blocks_.x()) &&
           static_cast<unsigned>(gby - origin_block_.y()) < static_cast<unsigned>(blocks_.y()) &&
           static_cast<unsigned>(gbz - origin_block_.z()) < static_cast<unsigned>(blocks_.z());
  }
  Eigen::Vector3i globalBlockOfStorage(int storage_block) const;
  /// Storage addressing split per axis. Block-major storage with a ring offset per axis is
  /// separable, so window-relative voxel (x, y, z) is voxelData()[voxel[0][x] + voxel[1][y] +
  /// voxel[2][z]] and window-relative block (bx, by, bz) is storage block block[0][bx] +
  /// block[1][by] + block[2][bz]: hot loops add three table entries instead of wrapping and
  /// multiplying. Rebuilt when the window moves.
  struct AxisAddressing {
    std::array<std::vector<std::int32_t>, 3> voxel;
    std::array<std::vector<std::int32_t>, 3> block;
  };
  const AxisAddressing& axisAddressing() const { return axis_addressing_; }
  const Voxel* voxelData() const { return voxels_.data(); }
  /// Storage slot of the window's min corner block per axis (storage block index per axis =
  /// (window-relative block + ring offset) mod blocks per axis).
  Eigen::Vector3i ringOffset() const { return ring_offset_; }
  /// Per storage block, the minimum SDF (storageBlockMinSdf), densely.
  const float* blockMinSdfData() const { return block_min_sdf_.data(); }
  /// SuperblockState per window-relative superblock, x fastest, with three bytes of padding at
  /// the end (so that 32-bit gathers may read any entry).
  const std::uint8_t* superblockStateData() const { return super_state_.data(); }
  const Voxel* blockData(int storage_block) const { return voxels_.data() + std::size_t(storage_block) * kBlockVoxels; }
  bool storageBlockHasData(int storage_block) const { return block_has_data_[storage_block] != 0; }
  float storageBlockMinSdf(int storage_block) const { return block_min_sdf_[storage_block]; }
  int blockCount() const { return blocks_.prod(); }
  Eigen::Vector3i blocksPerAxis() const { return blocks_; }
  Eigen::Vector3i originBlock() const { return origin_block_; }

 private:
  void clearStorageBlock(int storage_block);
  /// Counts this frame once on every column its measured points fall on (columnSeenFrames).
  void markSeenColumns(const FusionFrame& frame, const Eigen::Isometry3d& T_world_camera, float dmin, float dmax);
  std::size_t columnSlot(int gx, int gy) const {
    return std::size_t(floorModPos(gy, blocks_.y() * kBlock)) * std::size_t(blocks_.x() * kBlock) + std::size_t(floorModPos(gx, blocks_.x() * kBlock));
  }
  void updateOccupancySummary();
  void updateAxisAddressing();
  /// Marks (into `list`) the blocks the segment a -> b (block units) passes through; safe to
  /// call from several workers at once (the stamps are claimed atomically).
  void markBlocksAlong(const Eigen::Vector3d& a_blocks, const Eigen::Vector3d& b_blocks, std::vector<int>& list);
  void markCarvingCandidates(const FusionFrame& frame, const Eigen::Isometry3d& T_world_camera, float dmin);
  void markBlock(const Eigen::Vector3i& global_block, std::vector<int>& list) {
    if (!containsBlock(global_block.x(), global_block.y(), global_block.z())) return;
    const int s = storageBlockInWindow(global_block.x(), global_block.y(), global_block.z());
    std::atomic_ref<std::uint32_t> stamp(block_stamp_[s]);
    if (stamp.load(std::memory_order_relaxed) == stamp_ || stamp.exchange(stamp_, std::memory_order_relaxed) == stamp_) return;
    list.push_back(s);
  }

  static int floorModPos(int a, int b) {
    const int r = a % b;
    return r < 0 ? r + b : r;
  }

  FusionConfig config_;
  double voxel_size_;
  double inv_voxel_size_;
  Eigen::Vector3i blocks_;        ///< blocks per axis
  Eigen::Vector3i origin_block_;  ///< global block index of the window's min corner
  Eigen::Vector3i ring_offset_;   ///< floorMod(origin_block_, blocks_): storage slot of the min corner
  std::vector<Voxel> voxels_;
  AxisAddressing axis_addressing_;
  std::vector<std::uint8_t> block_has_data_;
  std::vector<float> block_min_sdf_;  ///< per storage block, +inf when empty
  std::vector<std::uint32_t> block_stamp_;
  std::uint32_t stamp_ = 0;
  std::vector<std::uint32_t> column_seen_;   ///< per window column (ring slot): frames with a point on it
  std::vector<std::uint32_t> column_stamp_;  ///< per window column: the last frame that counted
  std::uint32_t seen_frame_ = 0;
  std::vector<int> active_;  ///< storage blocks touched by the current frame (capacity = all)
  /// Per-frame summary of the depth image in kTilePx x kTilePx tiles: farthest valid depth
  /// (-inf when none), for the block-level carving test.
  static constexpr int kTilePx = 16;
  int tiles_x_ = 0, tiles_y_ = 0;
  std::vector<float> tile_max_depth_;
  std::vector<PixelBand> pixels_;  ///< per pixel of the current frame (integrate)
  std::vector<float> pixel_depth_;  ///< pixels_[i].depth_m, densely (the AVX2 kernel's gathers)
  std::vector<float> pixel_sigma_;  ///< the sigma each pixel's band and weight came from (the AVX2 kernel)
  std::vector<float> behind_limit_;  ///< per pixel of the current frame: band behind the surface at most (rim_behind_factor)
  std::vector<float> rim_distance_px_;  ///< scratch of rimBehindLimits (kept: no per-frame allocation)
  Eigen::Vector3i super_dims_;
  std::vector<std::uint8_t> super_state_;  ///< SuperblockState per superblock
  Eigen::Vector3i data_lo_, data_hi_;
  std::vector<std::int64_t> worker_updates_, worker_carved_;
  std::vector<std::vector<int>> worker_marked_;  ///< per worker: blocks it marked (capacity = all)
  std::vector<int> worker_valid_;
  mutable std::unique_ptr<WorkerPool> pool_;
};

/// floor(a / b) for integers (b > 0).
inline int floorDiv(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }
inline int floorMod(int a, int b) {
  const int r = a % b;
  return r < 0 ? r + b : r;
}

}  // namespace footfall::fusion
