#include "footfall/terrain/segmentation.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <atomic>
#include <cstdint>
#include <exception>
#include <limits>
#include <optional>
#include <thread>
#include <unordered_map>

#include <Eigen/Eigenvalues>

#include "footfall/core/angles.hpp"
#include "footfall/core/error.hpp"
#include "footfall/core/log.hpp"
#include "footfall/terrain/plane_moments.hpp"
#include "footfall/terrain/regions.hpp"
#include "footfall/terrain/segment_split.hpp"

namespace footfall::terrain {
namespace {

using ByteLayer = Eigen::Matrix<unsigned char, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

Eigen::Vector3d cellPoint(const Heightmap& map, int r, int c) {
  const GridGeometry& g = map.geometry;  // GridGeometry::cellCenter, inlined
  return {g.origin.x() + (c + 0.5) * g.resolution_m, g.origin.y() + (r + 0.5) * g.resolution_m, static_cast<double>(map.height(r, c))};
}

double cellSigma(const Heightmap& map, int r, int c) {
  if (map.variance.size() == 0) return 0.0;
  const float v = map.variance(r, c);
  return std::isfinite(v) && v > 0 ? std::sqrt(static_cast<double>(v)) : 0.0;
}

/// Total least-squares plane of the cell centres (as core's fitPlane, without copying the
/// points: two passes over the cells). `forEach(f)` calls f(row, col) for every cell.
template <class ForEach>
std::optional<PlaneFit> fitCells(const Heightmap& map, std::size_t count, const ForEach& forEach) {
  if (count < 3) return std::nullopt;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  forEach([&](int r, int c) { centroid += cellPoint(map, r, c); });
  centroid /= static_cast<double>(count);
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  forEach([&](int r, int c) {
    const Eigen::Vector3d d = cellPoint(map, r, c) - centroid;
    scatter.noalias() += d * d.transpose();
  });
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  const Eigen::Vector3d ev = eig.eigenvalues();
  if (!(ev(1) > 1e-12 * std::max(1.0, ev(2)))) return std::nullopt;  // collinear cells
  PlaneFit fit;
  fit.plane = Plane::fromPointNormal(centroid, eig.eigenvectors().col(0)).orientedUp();
  fit.num_points = count;
  double sum_sq = 0.0;
  forEach([&](int r, int c) {
    const double d = std::abs(fit.plane.signedDistance(cellPoint(map, r, c)));
    sum_sq += d * d;
    fit.max_residual_m = std::max(fit.max_residual_m, d);
  });
  fit.rms_residual_m = std::sqrt(sum_sq / static_cast<double>(count));
  return fit;
}

std::optional<PlaneFit> fitCells(const Heightmap& map, const std::vector<Eigen::Vector2i>& cells) {
  return fitCells(map, cells.size(), [&cells](const auto& f) {
    for (const auto& p : cells) f(p.x(), p.y());
  });
}

/// Runs body(item) for items 0 .. n-1 on `threads` threads (the calling one included), each
/// thread taking the next unclaimed item. Exceptions are rethrown on the calling thread.
template <class Body>
void parallelFor(int n, int threads, const Body& body) {
  threads = std::clamp(threads, 1, std::max(1, n));
  if (threads == 1) {
    for (int i = 0; i < n; ++i) body(i);
    return;
  }
  std::atomic<int> next{0};
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(threads));
  auto work = [&](int t) {
    try {
      for (int i = next++; i < n; i = next++) body(i);
    } catch (...) {
      errors[static_cast<std::size_t>(t)] = std::current_exception();
      next = n;
    }
  };
  std::vector<std::thread> workers;
  workers.reserve(static_cast<std::size_t>(threads - 1));
  for (int t = 1; t < threads; ++t) workers.emplace_back(work, t);
  work(0);
  for (auto& w : workers) w.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

/// Rows per band of the surface analysis: fixed, so the result does not depend on the number
/// of threads (each band restarts its sliding sums).
constexpr int kBandRows = 100;

}  // namespace

ConvexPolygon2 contactPatch(const FootConfig& foot) {
  return ConvexPolygon2::rectangle(foot.contact_length_m, foot.contact_width_m);
}

SurfaceAnalysis analyzeSurface(const Heightmap& map, const TerrainConfig& config) {
  const int R = map.geometry.rows, C = map.geometry.cols;
  const double res = map.geometry.resolution_m;
  SurfaceAnalysis s;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  s.normal_x = GridLayer::Constant(R, C, nan);
  s.normal_y = GridLayer::Constant(R, C, nan);
  s.normal_z = GridLayer::Constant(R, C, nan);
  s.residual_m = GridLayer::Constant(R, C, nan);
  s.slope_x = GridLayer::Constant(R, C, nan);
  s.slope_y = GridLayer::Constant(R, C, nan);
  s.gated = ByteLayer::Zero(R, C);
  s.planar = ByteLayer::Zero(R, C);
  if (R <= 0 || C <= 0) return s;

  // A layer that carries no information (absent, all NaN or all zero) is not used for gating:
  // ground-truth rasters have neither variance nor observation counts.
  const bool use_obs = map.observations.size() != 0 && map.observations.maxCoeff() > 0;
  const bool use_var = map.variance.size() != 0 &&
                       std::any_of(map.variance.data(), map.variance.data() + map.variance.size(), [](float v) { return std::isfinite(v); });
  const int bands = (R + kBandRows - 1) / kBandRows;
  const int threads = config.threads;

  // Gating, with per-row height sums (added in row order, so the reference height does not
  // depend on the number of threads).
  std::vector<double> row_sum(static_cast<std::size_t>(R), 0.0);
  std::vector<long long> row_count(static_cast<std::size_t>(R), 0);
  parallelFor(bands, threads, [&](int band) {
    for (int r = band * kBandRows; r < std::min(R, (band + 1) * kBandRows); ++r) {
      const float* z_row = map.height.data() + static_cast<std::size_t>(r) * C;
      unsigned char* g_row = s.gated.data() + static_cast<std::size_t>(r) * C;
      double sum = 0.0;
      long long count = 0;
      for (int c = 0; c < C; ++c) {
        const float z = z_row[c];
        if (!std::isfinite(z)) continue;
        // A cell with exactly zero variance is ground truth (simulator rasters): its single
        // "observation" is not a confidence, so the observation gate does not apply to it.
        const bool exact = use_var && map.variance(r, c) == 0.0f;
        if (use_obs && !exact && map.observations(r, c) < config.min_observations) continue;
        if (use_var) {
          const float v = map.variance(r, c);
          if (!std::isfinite(v) || v > config.max_height_variance_m2) continue;
        }
        g_row[c] = 1;
        sum += z;
        ++count;
      }
      row_sum[static_cast<std::size_t>(r)] = sum;
      row_count[static_cast<std::size_t>(r)] = count;
    }
  });
  double z_sum = 0.0;
  long long z_count = 0;
  for (int r = 0; r < R; ++r) {
    z_sum += row_sum[static_cast<std::size_t>(r)];
    z_count += row_count[static_cast<std::size_t>(r)];
  }
  if (z_count == 0) return s;
  const double z_ref = z_sum / static_cast<double>(z_count);

  // Sliding-window sums of the moments (1, x, y, z, xx, xy, yy, xz, yz, zz) of the gated cells,
  // x/y in cell units: per column a running sum over the window's rows, then a running sum
  // along the row, so every window's least-squares plane z = a x + b y + c costs O(1) and the
  // memory is one row per band (a full integral image would be 80 bytes per cell). Bands of
  // rows run in parallel, each starting its sums afresh.
  constexpr int K = 10;
  const int half = std::max(1, static_cast<int>(std::lround(config.normal_radius_m / res)));
  const double cos_max_slope = std::cos(degToRad(config.max_slope_deg));
  const double inv_res = 1.0 / res;
  parallelFor(bands, threads, [&](int band) {
    const int r_begin = band * kBandRows, r_end = std::min(R, (band + 1) * kBandRows);
    std::vector<std::array<double, K>> column(static_cast<std::size_t>(C), std::array<double, K>{});
    auto addRow = [&](int r, double sign) {
      const unsigned char* g_row = s.gated.data() + static_cast<std::size_t>(r) * C;
      const float* z_row = map.height.data() + static_cast<std::size_t>(r) * C;
      for (int c = 0; c < C; ++c) {
        if (!g_row[c]) continue;
        const double x = c, y = r, z = z_row[c] - z_ref;
        const std::array<double, K> m = {1, x, y, z, x * x, x * y, y * y, x * z, y * z, z * z};
        auto& col = column[static_cast<std::size_t>(c)];
        for (int k = 0; k < K; ++k) col[k] += sign * m[k];
      }
    };
    for (int r = std::max(0, r_begin - half); r < std::min(R, r_begin + half); ++r) addRow(r, 1.0);
    for (int r = r_begin; r < r_end; ++r) {
      if (r + half < R) addRow(r + half, 1.0);
      if (r - half - 1 >= 0 && r - half - 1 >= r_begin - half) addRow(r - half - 1, -1.0);
      const unsigned char* g_row = s.gated.data() + static_cast<std::size_t>(r) * C;
      std::array<double, K> m{};
      for (int c = 0; c < std::min(C, half); ++c)
        for (int k = 0; k < K; ++k) m[k] += column[static_cast<std::size_t>(c)][k];
      for (int c = 0; c < C; ++c) {
        if (c + half < C)
          for (int k = 0; k < K; ++k) m[k] += column[static_cast<std::size_t>(c + half)][k];
        if (c - half - 1 >= 0)
          for (int k = 0; k < K; ++k) m[k] -= column[static_cast<std::size_t>(c - half - 1)][k];
        if (!g_row[c]) continue;
        const double n = std::floor(m[0] + 0.5);  // a count: m[0] >= 0 (std::round is slow here)
        if (n < 6) continue;
        // Multiplications by reciprocals: divisions dominated this loop.
        const double inv_n = 1.0 / n;
        const double mx = m[1] * inv_n, my = m[2] * inv_n, mz = m[3] * inv_n;
        const double cxx = m[4] * inv_n - mx * mx, cxy = m[5] * inv_n - mx * my, cyy = m[6] * inv_n - my * my;
        const double cxz = m[7] * inv_n - mx * mz, cyz = m[8] * inv_n - my * mz, czz = m[9] * inv_n - mz * mz;
        const double det = cxx * cyy - cxy * cxy;
        if (!(det > 1e-6 * (cxx + cyy) * (cxx + cyy)) || cxx < 0.2 || cyy < 0.2) continue;  // window spans ~one line
        const double inv_det = 1.0 / det;
        const double ga = (cyy * cxz - cxy * cyz) * inv_det, gb = (cxx * cyz - cxy * cxz) * inv_det;
        const double var = std::max(0.0, czz - ga * cxz - gb * cyz);
        const double sx = ga * inv_res, sy = gb * inv_res;
        const double inv_norm = 1.0 / std::sqrt(1.0 + sx * sx + sy * sy);
        const std::size_t i = static_cast<std::size_t>(r) * C + c;
        s.slope_x.data()[i] = static_cast<float>(sx);
        s.slope_y.data()[i] = static_cast<float>(sy);
        s.normal_x.data()[i] = static_cast<float>(-sx * inv_norm);
        s.normal_y.data()[i] = static_cast<float>(-sy * inv_norm);
        s.normal_z.data()[i] = static_cast<float>(inv_norm);
        const double residual = std::sqrt(var) * inv_norm;  // vertical RMS -> distance to the plane
        s.residual_m.data()[i] = static_cast<float>(residual);
        if (residual <= config.max_fit_residual_m && inv_norm >= cos_max_slope) s.planar.data()[i] = 1;
      }
    }
  });
  return s;
}

namespace {

/// Clears the cells of `mask` whose square lies closer than margin_m to a known cell outside
/// the segment that rises more than height_m (+2 sigma) above the segment's plane, so that no
/// region puts the contact patch (and the larger sole around it) against a step up.
void clearStepUps(CellMask& mask, const Heightmap& map, const Plane& plane, double margin_m, double height_m) {
  if (!(margin_m > 0) || mask.rows == 0 || !(plane.normal.z() > 1e-3)) return;
  const GridGeometry& g = map.geometry;
  const double res = g.resolution_m;
  // Offsets (in cells) whose squares are nearer than the margin: gap max(|d| - 1, 0) cells per axis.
  const int k = static_cast<int>(std::floor(margin_m / res - 1e-9)) + 1;
  std::vector<Eigen::Vector2i> offsets;
  for (int dr = -k; dr <= k; ++dr)
    for (int dc = -k; dc <= k; ++dc) {
      const double gy = std::max(std::abs(dr) - 1, 0), gx = std::max(std::abs(dc) - 1, 0);
      if (res * std::sqrt(gx * gx + gy * gy) < margin_m - 1e-9) offsets.emplace_back(dr, dc);
    }
  const int W = mask.cols + 2 * k, H = mask.rows + 2 * k;
  std::vector<unsigned char> visited(static_cast<std::size_t>(W) * H, 0);
  std::vector<Eigen::Vector2i> obstacles;  // mask coordinates
  auto higher = [&](int r, int c) {
    const int gr = mask.row0 + r, gc = mask.col0 + c;
    if (gr < 0 || gc < 0 || gr >= g.rows || gc >= g.cols) return false;
    const float z = map.height(gr, gc);
    if (!std::isfinite(z)) return false;  // unknown is not evidence of a step
    const Eigen::Vector2d xy = g.cellCenter(gr, gc);
    const auto zp = plane.heightAt(xy.x(), xy.y());
    return zp && z - *zp > height_m + 2.0 * cellSigma(map, gr, gc);
  };
  for (int r = 0; r < mask.rows; ++r)
    for (int c = 0; c < mask.cols; ++c) {
      if (!mask.at(r, c)) continue;
      bool boundary = false;  // an 8-neighbour outside: every outside cell within k of the segment is within k of such a cell
      for (int dr = -1; dr <= 1 && !boundary; ++dr)
        for (int dc = -1; dc <= 1 && !boundary; ++dc) boundary = !mask.at(r + dr, c + dc);
      if (!boundary) continue;
      for (const auto& d : offsets) {
        const int rr = r + d.x(), cc = c + d.y();
        if (mask.at(rr, cc)) continue;
        unsigned char& seen = visited[static_cast<std::size_t>(rr + k) * W + (cc + k)];
        if (seen) continue;
        seen = 1;
        if (higher(rr, cc)) obstacles.emplace_back(rr, cc);
      }
    }
  for (const auto& o : obstacles)
    for (const auto& d : offsets) {
      const int rr = o.x() + d.x(), cc = o.y() + d.y();
      if (mask.at(rr, cc)) mask.inside[static_cast<std::size_t>(rr) * mask.cols + cc] = 0;
    }
}

/// Narrowest half width of the halved yaw intervals tried for a region of half width `full_half`
/// (full_half / 2^k, the last one not below min_yaw_half_range_rad).
double narrowestHalfRange(const TerrainConfig& config, double full_half) {
  double half = full_half;
  while (0.5 * half >= config.min_yaw_half_range_rad * (1 - 1e-9)) half *= 0.5;
  return half;
}

/// Regions of one segment (steps 5-6), ids left to the caller.
std::vector<SafeRegion> segmentRegions(const Heightmap& map, Segment& seg, const TerrainConfig& config,
                                       const ConvexPolygon2& patch, RegionShape shape) {
  std::vector<SafeRegion> regions;
  CellMask mask = CellMask::fromCells(map.geometry, seg.cells);
  const double h = config.course_heading_rad, w = config.yaw_half_range_rad;
  seg.dominant_direction_rad = dominantDirection(mask, h);
  // The paper's convex hull baseline stays as the paper had it.
  if (shape == RegionShape::Inner) clearStepUps(mask, map, seg.fit.plane, config.step_up_margin_m, config.step_up_height_m);
  std::vector<std::array<double, 2>> intervals = {{h - w, h + w}};
  if (std::abs(seg.dominant_direction_rad - h) > config.yaw_merge_rad)
    intervals.push_back({seg.dominant_direction_rad - w, seg.dominant_direction_rad + w});

  std::vector<ConvexPolygon2> polygons;
  if (shape == RegionShape::ConvexHull) {
    polygons.push_back(convexHullRegion(mask));
  } else {
    InnerRegionOptions opt;
    opt.max_regions = config.max_regions_per_segment;
    opt.min_new_coverage = config.min_new_coverage;
    opt.min_new_area_m2 = config.min_new_area_m2;
    const double dir = seg.dominant_direction_rad;
    opt.direction_rad = std::abs(std::remainder(dir, kPi / 2)) < 1e-9 ? 0.0 : dir;
    opt.foot_half_extents = Eigen::Vector2d::Zero();
    // Pieces only need to hold the foot for the narrowest yaw interval a region may be offered
    // with (below); wider intervals are kept where they fit.
    for (const auto& iv : intervals) {
      const double mid = 0.5 * (iv[0] + iv[1]), narrowest = narrowestHalfRange(config, 0.5 * (iv[1] - iv[0]));
      opt.foot_half_extents = opt.foot_half_extents.cwiseMax(sweptFootExtents(patch, opt.direction_rad, mid - narrowest, mid + narrowest));
    }
    polygons = innerConvexRegions(mask, opt);
  }
  for (const ConvexPolygon2& poly : polygons) {
    if (poly.empty() || poly.area() < config.min_region_area_m2) continue;
    // Mean observation count of the segment's cells whose centres the polygon contains.
    double obs = 0.0;
    int n_obs = 0;
    if (map.observations.size() != 0)
      forEachCellInside(mask, poly, [&](int gr, int gc) {
        obs += map.observations(gr, gc);
        ++n_obs;
      });
    auto offer = [&](double yaw_min, double yaw_max) {
      const FootHalfspaces fh = shrinkForFoot(poly, patch, yaw_min, yaw_max);
      if (footCentreSet(fh, 0.5 * (yaw_min + yaw_max)).empty()) return false;  // smaller than a foot
      SafeRegion region;
      region.plane = seg.fit.plane;
      region.polygon = poly;
      region.A = fh.A;
      region.b = fh.b;
      region.yaw_min_rad = yaw_min;
      region.yaw_max_rad = yaw_max;
      region.area_m2 = poly.area();
      region.mean_observations = n_obs > 0 ? obs / n_obs : seg.mean_observations;
      regions.push_back(std::move(region));
      return true;
    };
    for (const auto& full : intervals) {
      // A foot that must fit for every yaw of the full interval may not fit on a narrow block
      // (a 0.2 m wide, 15 deg tilted cinder block with yaw +-pi/8); the region is then offered
      // for narrower yaw intervals (halved down to min_yaw_half_range_rad), each just as
      // conservative for the yaws it states: the one about the same direction and the two at the
      // full interval's ends, so that a foot on a narrow top can still turn out (a turned stance
      // foot reaches farther diagonally: a long step over a gap may need it).
      if (offer(full[0], full[1])) continue;
      const double mid = 0.5 * (full[0] + full[1]), full_half = 0.5 * (full[1] - full[0]);
      const double narrowest = narrowestHalfRange(config, full_half);
      for (double half = 0.5 * full_half; half >= narrowest * (1 - 1e-9); half *= 0.5) {
        if (!offer(mid - half, mid + half)) continue;
        offer(full[0], full[0] + 2 * half);
        offer(full[1] - 2 * half, full[1]);
        break;
      }
    }
  }
  return regions;
}

}  // namespace

SegmentationResult segmentTerrain(const Heightmap& map, const TerrainConfig& config, const FootConfig& foot, RegionShape shape) {
  config.validate();
  foot.validate();
  SegmentationResult out;
  out.regions.frame = map.frame;
  if (map.geometry.rows <= 0 || map.geometry.cols <= 0 || map.height.size() == 0) {
    log().warn("segmentation: the heightmap is empty; no regions");
    return out;
  }
  map.validate();
  const int R = map.geometry.rows, C = map.geometry.cols;
  const std::size_t N = static_cast<std::size_t>(R) * static_cast<std::size_t>(C);
  if (N >= static_cast<std::size_t>(std::numeric_limits<int>::max()))
    fail(ErrorCategory::Input, "heightmap of {} x {} cells is too large to segment", R, C);
  const double res = map.geometry.resolution_m, cell_area = res * res;
  using Clock = std::chrono::steady_clock;

  const auto t_start = Clock::now();
  auto t_last = t_start;
  auto lap = [&t_last](double& into) {
    const auto now = Clock::now();
    into = std::chrono::duration<double, std::milli>(now - t_last).count();
    t_last = now;
  };
  out.labels = GridCountLayer::Constant(R, C, -1);
  out.surface = analyzeSurface(map, config);
  lap(out.timings.surface_ms);
  const SurfaceAnalysis& s = out.surface;
  if (s.gated.size() == 0 || s.gated.maxCoeff() == 0) {
    log().warn("segmentation: no cell of the {} x {} heightmap is known and well observed; no regions", R, C);
    return out;
  }

  // Flat row-major views of the layers (cell index i = r * C + c).
  int* label = out.labels.data();
  const unsigned char* planar = s.planar.data();
  const unsigned char* gated = s.gated.data();
  const float* height = map.height.data();
  const float *nx = s.normal_x.data(), *ny = s.normal_y.data(), *nz = s.normal_z.data();
  const float *slope_x = s.slope_x.data(), *slope_y = s.slope_y.data();
  const std::array<int, 4> dr = {-1, 1, 0, 0}, dc = {0, 0, -1, 1};
  // Height continuity between neighbours i -> j (offset dr, dc): the step minus what the slope
  // (sx, sy) at i predicts.
  auto continuous = [&](double sx, double sy, std::size_t i, std::size_t j, int d_r, int d_c) {
    const double predicted = sx * d_c * res + sy * d_r * res;
    return std::abs(static_cast<double>(height[j]) - height[i] - predicted) <= config.max_height_step_m;
  };

  // 3a. Region growing of planar cells against the segment's running plane, breadth first. A
  // cell joins when its local normal is within max_normal_difference_deg of the segment plane's
  // normal, it lies within max_plane_distance_m (+2 sigma) of that plane and its height continues
  // from the neighbour it is reached from. Comparing with the segment's plane (not with the
  // neighbour's normal) keeps a chain of gradually turning windows across a crease (a flat block
  // edge to edge with a slightly tilted one) from joining two faces into one segment whose plane
  // fits neither. The plane is refitted (least squares z = a x + b y + c over the segment's cells)
  // each time the segment doubles. All segments share one array: segment k is
  // order[begin[k], begin[k+1]).
  const double cos_normal = std::cos(degToRad(config.max_normal_difference_deg));
  const double cos_seed = std::cos(degToRad(0.5 * config.max_normal_difference_deg));
  // Noise-aware normal tolerance: a fused cell's local normal is off by up to about
  // atan(2 sigma / window radius) (height errors of a fused map are correlated over a window, so
  // a bump of sigma tilts the whole fit), so the tolerance is widened by that much, up to
  // noisy_normal_difference_cap_deg. Exact cells (ground truth: variance 0 or absent) keep the
  // strict tolerance. Per cell: the cosine of the full tolerance and of half of it (seeds).
  std::vector<float> cos_tol, cos_tol_seed;
  // Twice the height sigma of every gated cell (0 where exact or without a variance layer),
  // computed once: the tolerances below ask for it at every neighbour test.
  std::vector<float> two_sigma;
  {
    bool noisy = false;
    if (map.variance.size() != 0)
      for (std::size_t i = 0; i < N && !noisy; ++i) noisy = gated[i] && map.variance.data()[i] > 0.0f;
    if (noisy) {
      two_sigma.assign(N, 0.0f);
      cos_tol.assign(N, static_cast<float>(cos_normal));
      cos_tol_seed.assign(N, static_cast<float>(cos_seed));
      // Without trigonometry per cell (it dominated this loop): with u = 2 sigma / radius and
      // base angle b, cos(b + atan u) = (cos b - u sin b) / sqrt(1 + u^2); the half angle's
      // cosine is sqrt((1 + cos) / 2); the cap applies from u = tan(cap - b).
      const double base = degToRad(config.max_normal_difference_deg);
      const double cap = std::max(base, degToRad(config.noisy_normal_difference_cap_deg));
      const double cos_b = std::cos(base), sin_b = std::sin(base), u_cap = std::tan(cap - base), cos_cap = std::cos(cap);
      const double inv_radius = 1.0 / config.normal_radius_m;
      const float* var = map.variance.data();
      const int bands = (R + kBandRows - 1) / kBandRows;
      parallelFor(bands, config.threads, [&](int band) {
        const std::size_t i_end = static_cast<std::size_t>(std::min(R, (band + 1) * kBandRows)) * C;
        for (std::size_t i = static_cast<std::size_t>(band) * kBandRows * C; i < i_end; ++i) {
          const float v = var[i];
          if (!gated[i] || !(std::isfinite(v) && v > 0)) continue;  // cellSigma: 0
          two_sigma[i] = static_cast<float>(2.0 * std::sqrt(static_cast<double>(v)));
          if (!(two_sigma[i] > 0.0f)) continue;
          const double u = two_sigma[i] * inv_radius;
          const double cos_t = u >= u_cap ? cos_cap : (cos_b - u * sin_b) / std::sqrt(1.0 + u * u);
          cos_tol[i] = static_cast<float>(cos_t);
          cos_tol_seed[i] = static_cast<float>(std::sqrt(0.5 * (1.0 + cos_t)));
        }
      });
    }
  }
  auto cosTolerance = [&](std::size_t q) { return cos_tol.empty() ? cos_normal : static_cast<double>(cos_tol[q]); };
  auto cosSeedTolerance = [&](std::size_t q) { return cos_tol_seed.empty() ? cos_seed : static_cast<double>(cos_tol_seed[q]); };
  // Plane-distance tolerance of cell q: base + 2 sigma for measured cells; an exact cell (ground
  // truth, variance exactly 0) lies on its face's plane to rounding, so it takes the much
  // tighter exact_plane_distance_m: a cell of a neighbouring face a few degrees off then stops
  // joining within a cell of the crease (a 4 mm band reaches 3-4 cm past a 6 deg crease).
  const float* variance = map.variance.size() != 0 ? map.variance.data() : nullptr;
  // A ground-truth raster resampled into another frame by nearest cell (the walking loop's map
  // in the drifting estimate frame) is off a face that slopes along a grid axis by up to half a
  // cell times the slope, so the exact tolerance grows by that much (`plane_slope`: tan of the
  // tilt). Faces sloping diagonally may fragment more; step 3d merges the pieces again.
  const double half_cell_m = 0.5 * res;
  auto distanceTolerance = [&](std::size_t q, double base, double plane_slope) {
    if (variance && variance[q] == 0.0f) return std::min(base, config.exact_plane_distance_m + half_cell_m * plane_slope);
    return two_sigma.empty() ? base : base + two_sigma[q];
  };
  const double inv_res = 1.0 / res;
  std::vector<int> order(N);
  std::vector<std::size_t> begin;
  std::size_t tail = 0;
  // Seeds first from cells whose normal agrees with the cells half a window away on all four
  // sides (the interior of a face), then from any planar cell left: a seed on a window that
  // straddles a crease would give the segment an in-between plane.
  const int seed_offset = std::max(1, static_cast<int>(std::lround(config.normal_radius_m / res)));
  auto interior = [&](std::size_t i, int r, int c) {
    if (r < seed_offset || c < seed_offset || r + seed_offset >= R || c + seed_offset >= C) return false;
    const std::size_t off[4] = {i - static_cast<std::size_t>(seed_offset) * C, i + static_cast<std::size_t>(seed_offset) * C,
                                i - static_cast<std::size_t>(seed_offset), i + static_cast<std::size_t>(seed_offset)};
    const double cos_i = cosSeedTolerance(i);
    for (std::size_t q : off)
      if (!planar[q] || nx[i] * nx[q] + ny[i] * ny[q] + nz[i] * nz[q] < std::min(cos_i, cosSeedTolerance(q))) return false;
    return true;
  };
  for (int pass = 0; pass < 2; ++pass)
    for (std::size_t start = 0; start < N; ++start) {
      if (!planar[start] || label[start] >= 0) continue;
      const int r0 = static_cast<int>(start / C), c0 = static_cast<int>(start % C);
      if (pass == 0 && !interior(start, r0, c0)) continue;
      const int id = static_cast<int>(begin.size());
      begin.push_back(tail);
      label[start] = id;
      order[tail++] = static_cast<int>(start);
      // Plane z = z0 + a (c - c0) + b (r - r0) in cell units, starting from the seed's local fit.
      const double z0 = height[start];
      double a = slope_x[start] * res, b = slope_y[start] * res, c_off = 0.0;
      // The plane's normal and slope, recomputed only when the plane changes.
      double pnx = 0, pny = 0, pnz = 1, plane_slope = 0, inv_norm = 1;
      auto derive = [&] {
        const double sx = a * inv_res, sy = b * inv_res;
        inv_norm = 1.0 / std::sqrt(1.0 + sx * sx + sy * sy);
        pnx = -sx * inv_norm;
        pny = -sy * inv_norm;
        pnz = inv_norm;
        plane_slope = std::sqrt(sx * sx + sy * sy);
      };
      derive();
      // Moments of the segment's cells relative to the seed: 1, x, y, z, xx, xy, yy, xz, yz.
      double m[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
      std::size_t refit_at = 16;
      for (std::size_t head = begin.back(); head < tail; ++head) {
        const int cell = order[head];
        const int r = cell / C, c = cell - r * C;  // 32-bit division (64-bit is several times slower)
        const auto p = static_cast<std::size_t>(cell);
        {
          const double x = c - c0, y = r - r0, z = height[p] - z0;
          m[0] += 1;
          m[1] += x;
          m[2] += y;
          m[3] += z;
          m[4] += x * x;
          m[5] += x * y;
          m[6] += y * y;
          m[7] += x * z;
          m[8] += y * z;
        }
        if (head + 1 - begin.back() >= refit_at) {
          refit_at *= 2;
          // Normal equations of z = a x + b y + c, solved about the centroid.
          const double inv_n = 1.0 / m[0];
          const double mx = m[1] * inv_n, my = m[2] * inv_n, mz = m[3] * inv_n;
          const double cxx = m[4] * inv_n - mx * mx, cxy = m[5] * inv_n - mx * my, cyy = m[6] * inv_n - my * my;
          const double cxz = m[7] * inv_n - mx * mz, cyz = m[8] * inv_n - my * mz;
          const double det = cxx * cyy - cxy * cxy;
          if (det > 1e-6 * (cxx + cyy) * (cxx + cyy) && cxx > 0.2 && cyy > 0.2) {
            a = (cyy * cxz - cxy * cyz) / det;
            b = (cxx * cyz - cxy * cxz) / det;
            c_off = mz - a * mx - b * my;
            derive();
          }
        }
        for (int d = 0; d < 4; ++d) {
          const int rr = r + dr[d], cc = c + dc[d];
          if (rr < 0 || cc < 0 || rr >= R || cc >= C) continue;
          const std::size_t q = static_cast<std::size_t>(rr) * C + cc;
          if (!planar[q] || label[q] >= 0) continue;
          if (pnx * nx[q] + pny * ny[q] + pnz * nz[q] < cosTolerance(q)) continue;
          const double dz = height[q] - z0 - (a * (cc - c0) + b * (rr - r0) + c_off);
          if (std::abs(dz) * inv_norm > distanceTolerance(q, config.max_plane_distance_m, plane_slope)) continue;
          if (!continuous(slope_x[p], slope_y[p], p, q, dr[d], dc[d])) continue;
          label[q] = id;
          order[tail++] = static_cast<int>(q);
        }
      }
    }
  const std::size_t clusters = begin.size();
  begin.push_back(tail);

  // 3b. Core planes; tiny clusters (noise) are released before growing.
  const std::size_t min_core_cells = std::max<std::size_t>(6, static_cast<std::size_t>(0.25 * config.min_segment_area_m2 / cell_area));
  std::vector<Plane> core_plane(clusters);
  std::vector<char> alive(clusters, 0);
  parallelFor(static_cast<int>(clusters), config.threads, [&](int k) {
    const std::size_t b = begin[static_cast<std::size_t>(k)], e = begin[static_cast<std::size_t>(k) + 1];
    if (e - b < min_core_cells) return;
    const auto fit = fitCells(map, e - b, [&](const auto& f) {
      for (std::size_t i = b; i < e; ++i) f(order[i] / C, order[i] % C);
    });
    if (fit && fit->plane.normal.z() > 1e-3) {
      alive[static_cast<std::size_t>(k)] = 1;
      core_plane[static_cast<std::size_t>(k)] = fit->plane;
    }
  });
  for (std::size_t k = 0; k < clusters; ++k)
    if (!alive[k])
      for (std::size_t i = begin[k]; i < begin[k + 1]; ++i) label[order[i]] = -1;

  // 3c. Grow every segment at once (breadth first, so contested cells go to the nearer one) over
  // gated cells that lie on its plane: the edge cells whose local windows straddle a step.
  std::vector<int> grow;
  grow.reserve(tail + tail / 4);
  // A labelled cell with an unclaimed gated 4-neighbour: the only cells a growth can start from.
  auto frontier = [&](int r, int c) {
    for (int d = 0; d < 4; ++d) {
      const int rr = r + dr[d], cc = c + dc[d];
      if (rr < 0 || cc < 0 || rr >= R || cc >= C) continue;
      const std::size_t q = static_cast<std::size_t>(rr) * C + cc;
      if (gated[q] && label[q] < 0) return true;
    }
    return false;
  };
  // Only core cells with an unclaimed gated neighbour can grow: interior cells are left out of
  // the queue, which keeps the order of every push (and so the result) unchanged.
  for (std::size_t k = 0; k < clusters; ++k) {
    if (!alive[k]) continue;
    for (std::size_t i = begin[k]; i < begin[k + 1]; ++i) {
      const int cell = order[i];
      const int r = cell / C;
      if (frontier(r, cell - r * C)) grow.push_back(cell);
    }
  }
  const std::size_t core_cells = grow.size();
  const Eigen::Vector2d origin = map.geometry.origin;
  // Breadth-first growth from the queued cells (each labelled with the index of its plane in
  // `planes`) over unlabelled gated cells on the plane, from queue[from] on; grown cells are
  // appended to the queue.
  auto growOver = [&](std::vector<int>& queue, std::size_t from, const std::vector<Plane>& planes) {
    // Slopes of every plane, once (not per queued cell).
    std::vector<std::array<double, 3>> slopes(planes.size());
    for (std::size_t k = 0; k < planes.size(); ++k) {
      const Plane& plane = planes[k];
      const double sx = -plane.normal.x() / plane.normal.z(), sy = -plane.normal.y() / plane.normal.z();
      slopes[k] = {sx, sy, std::sqrt(sx * sx + sy * sy)};
    }
    for (std::size_t head = from; head < queue.size(); ++head) {
      const int cell = queue[head];
      const int r = cell / C, c = cell - r * C;
      const auto p = static_cast<std::size_t>(cell);
      const int id = label[p];
      const Plane& plane = planes[static_cast<std::size_t>(id)];
      const auto [sx, sy, plane_slope] = slopes[static_cast<std::size_t>(id)];
      for (int d = 0; d < 4; ++d) {
        const int rr = r + dr[d], cc = c + dc[d];
        if (rr < 0 || cc < 0 || rr >= R || cc >= C) continue;
        const std::size_t q = static_cast<std::size_t>(rr) * C + cc;
        if (!gated[q] || label[q] >= 0) continue;
        const double x = origin.x() + (cc + 0.5) * res, y = origin.y() + (rr + 0.5) * res;
        const double dz = height[q] - (plane.offset - plane.normal.x() * x - plane.normal.y() * y) / plane.normal.z();
        if (std::abs(dz) > distanceTolerance(q, config.grow_tolerance_m, plane_slope)) continue;
        if (!continuous(sx, sy, p, q, dr[d], dc[d])) continue;
        label[q] = id;
        queue.push_back(static_cast<int>(q));
      }
    }
  };
  growOver(grow, 0, core_plane);

  // 3d. Neighbouring segments on one plane are merged: faces within the normal tolerance that
  // meet without a step (blocks laid edge to edge with small tilts) support a foot together,
  // even where the exact-cell tolerances above split them at their seam. Two segments merge
  // when their planes' normals agree within merge_normal_difference_deg and, at every pair of
  // neighbouring cells between them, the two planes lie within max_plane_distance_m (+2 sigma).
  // Pairs are merged largest shared boundary first, each against the planes of the groups so
  // far, so a chain of small tilts cannot join faces further apart than the tolerance.
  std::vector<int> root(clusters);
  for (std::size_t k = 0; k < clusters; ++k) root[k] = static_cast<int>(k);
  const double cos_merge = std::cos(degToRad(config.merge_normal_difference_deg));
  {
    struct Contact {
      int a = 0, b = 0;
      std::size_t cells = 0;
      bool compatible = true;
    };
    std::vector<Contact> contacts;
    auto planeZ = [&](const Plane& pl, double x, double y) { return (pl.offset - pl.normal.x() * x - pl.normal.y() * y) / pl.normal.z(); };
    std::unordered_map<std::uint64_t, std::size_t> index;  // (a, b) -> contact
    auto contactOf = [&](int a, int b) -> Contact& {
      const std::uint64_t key = (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b);
      const auto [it, inserted] = index.try_emplace(key, contacts.size());
      if (inserted) contacts.push_back({a, b, 0, true});
      return contacts[it->second];
    };
    for (int r = 0; r < R; ++r)
      for (int c = 0; c < C; ++c) {
        const std::size_t p = static_cast<std::size_t>(r) * C + c;
        if (label[p] < 0) continue;
        for (int d = 1; d < 4; d += 2) {  // down and right neighbours: each pair once
          const int rr = r + (d == 1 ? 1 : 0), cc = c + (d == 3 ? 1 : 0);
          if (rr >= R || cc >= C) continue;
          const std::size_t q = static_cast<std::size_t>(rr) * C + cc;
          if (label[q] < 0 || label[q] == label[p]) continue;
          const int a = std::min(label[p], label[q]), b = std::max(label[p], label[q]);
          Contact& ct = contactOf(a, b);
          ++ct.cells;
          if (!ct.compatible) continue;
          const Plane &pa = core_plane[static_cast<std::size_t>(a)], &pb = core_plane[static_cast<std::size_t>(b)];
          for (std::size_t cell : {p, q}) {
            const int cr = static_cast<int>(cell / C), cc2 = static_cast<int>(cell % C);
            const double x = origin.x() + (cc2 + 0.5) * res, y = origin.y() + (cr + 0.5) * res;
            if (std::abs(planeZ(pa, x, y) - planeZ(pb, x, y)) > config.max_plane_distance_m + (two_sigma.empty() ? 0.0 : two_sigma[cell]))
              ct.compatible = false;
          }
        }
      }
    std::stable_sort(contacts.begin(), contacts.end(), [](const Contact& x, const Contact& y) { return x.cells > y.cells; });
    auto find = [&](int k) {
      while (root[static_cast<std::size_t>(k)] != k) k = root[static_cast<std::size_t>(k)] = root[static_cast<std::size_t>(root[static_cast<std::size_t>(k)])];
      return k;
    };
    std::vector<std::vector<int>> members(clusters);
    for (std::size_t k = 0; k < clusters; ++k) members[k] = {static_cast<int>(k)};
    // Point moments of every group (core and grown cells, xy relative to the map origin): the
    // plane a merge would give is checked against every member's plane, since two faces within
    // the tolerance can still make a merged plane that tilts past it (a 3 mm step at the seam).
    // Only groups with a compatible contact can merge: the others' moments are not needed.
    std::vector<char> may_merge(clusters, 0);
    for (const Contact& ct : contacts)
      if (ct.compatible) may_merge[static_cast<std::size_t>(ct.a)] = may_merge[static_cast<std::size_t>(ct.b)] = 1;
    std::vector<PlaneMoments> moments;
    if (std::any_of(may_merge.begin(), may_merge.end(), [](char m) { return m != 0; })) {
      moments.assign(clusters, PlaneMoments{});
      for (int r = 0; r < R; ++r)
        for (int c = 0; c < C; ++c) {
          const int l = label[static_cast<std::size_t>(r) * C + c];
          if (l >= 0 && may_merge[static_cast<std::size_t>(l)])
            moments[static_cast<std::size_t>(l)].add(Eigen::Vector3d((c + 0.5) * res, (r + 0.5) * res, height[static_cast<std::size_t>(r) * C + c]));
        }
    }
    for (const Contact& ct : contacts) {
      if (!ct.compatible) continue;
      const int ra = find(ct.a), rb = find(ct.b);
      if (ra == rb) continue;
      bool ok = true;
      for (int i : members[static_cast<std::size_t>(ra)])
        for (int j : members[static_cast<std::size_t>(rb)])
          ok = ok && core_plane[static_cast<std::size_t>(i)].normal.dot(core_plane[static_cast<std::size_t>(j)].normal) >= cos_merge;
      if (!ok) continue;
      PlaneMoments merged = moments[static_cast<std::size_t>(ra)];
      merged.add(moments[static_cast<std::size_t>(rb)]);
      const auto merged_normal = merged.normal();
      if (!merged_normal) continue;
      for (const int ab : {ra, rb})
        for (int i : members[static_cast<std::size_t>(ab)]) ok = ok && std::abs(merged_normal->dot(core_plane[static_cast<std::size_t>(i)].normal)) >= cos_merge;
      if (!ok) continue;
      const int lo = std::min(ra, rb), hi = std::max(ra, rb);
      moments[static_cast<std::size_t>(lo)] = merged;
      root[static_cast<std::size_t>(hi)] = lo;
      auto& m_lo = members[static_cast<std::size_t>(lo)];
      m_lo.insert(m_lo.end(), members[static_cast<std::size_t>(hi)].begin(), members[static_cast<std::size_t>(hi)].end());
      members[static_cast<std::size_t>(hi)].clear();
    }
    for (std::size_t k = 0; k < clusters; ++k) root[k] = find(static_cast<int>(k));
  }
  lap(out.timings.cluster_ms);

  // 4. Segment planes with residual and slope checks, floor removal, size filter. A segment's
  // cells: its core in breadth-first order, then the cells it grew over in growth order.
  // Merged segments (3d) live in the slot of their lowest index.
  std::vector<std::optional<Segment>> candidates(clusters);
  {
    std::vector<std::size_t> sizes(clusters, 0);
    for (std::size_t k = 0; k < clusters; ++k)
      if (alive[k]) sizes[static_cast<std::size_t>(root[k])] += begin[k + 1] - begin[k];
    for (std::size_t i = core_cells; i < grow.size(); ++i) ++sizes[static_cast<std::size_t>(root[static_cast<std::size_t>(label[grow[i]])])];
    for (std::size_t k = 0; k < clusters; ++k)
      if (sizes[k] > 0) candidates[k].emplace().cells.reserve(sizes[k]);
  }
  for (std::size_t k = 0; k < clusters; ++k) {
    if (!alive[k]) continue;
    auto& slot = candidates[static_cast<std::size_t>(root[k])];
    for (std::size_t i = begin[k]; i < begin[k + 1]; ++i) slot->cells.emplace_back(order[i] / C, order[i] % C);
  }
  for (std::size_t i = core_cells; i < grow.size(); ++i)
    candidates[static_cast<std::size_t>(root[static_cast<std::size_t>(label[grow[i]])])]->cells.emplace_back(grow[i] / C, grow[i] % C);
  const double cos_max_slope = std::cos(degToRad(config.max_slope_deg));
  // Observation mean, plane, residual and slope checks, floor removal; false = drop it.
  auto fitSegment = [&](Segment& seg) {
    seg.area_m2 = static_cast<double>(seg.cells.size()) * cell_area;
    if (seg.area_m2 < config.min_segment_area_m2) return false;
    double obs = 0.0;
    if (map.observations.size() != 0)
      for (const auto& p : seg.cells) obs += map.observations(p.x(), p.y());
    seg.mean_observations = obs / static_cast<double>(seg.cells.size());
    const auto fit = fitCells(map, seg.cells);
    if (!fit) return false;
    seg.fit = *fit;
    if (!(seg.fit.rms_residual_m <= config.max_fit_residual_m && seg.fit.plane.normal.z() >= cos_max_slope)) return false;
    if (config.remove_ground) {
      // The floor is known in the humanoid frame (the robot stands on it): drop near-horizontal
      // segments at its level, as the paper did before fitting regions.
      double mean_z = 0.0;
      for (const auto& p : seg.cells) mean_z += map.height(p.x(), p.y());
      mean_z /= static_cast<double>(seg.cells.size());
      if (std::abs(mean_z - config.ground_height_m) <= config.ground_tolerance_m && seg.fit.plane.tiltRad() <= degToRad(5.0))
        return false;
    }
    return true;
  };
  parallelFor(static_cast<int>(clusters), config.threads, [&](int k) {
    auto& slot = candidates[static_cast<std::size_t>(k)];
    if (slot && !fitSegment(*slot)) slot.reset();
  });
  std::vector<Segment> segments;
  for (auto& slot : candidates)
    if (slot) segments.push_back(std::move(*slot));

  // 4a. A segment whose faces differ in tilt (a block tilted 2 deg among flat ones, within the
  // growth's tolerances all along on a fused map) is cut into its faces (segment_split.hpp),
  // each refitted.
  if (config.split_normal_difference_deg > 0) {
    SegmentSplitOptions split;
    split.min_normal_difference_deg = config.split_normal_difference_deg;
    split.min_residual_reduction = config.split_min_residual_reduction;
    split.min_piece_area_m2 = config.min_segment_area_m2;
    std::vector<std::vector<Segment>> pieces(segments.size());
    parallelFor(static_cast<int>(segments.size()), config.threads, [&](int n) {
      const auto k = static_cast<std::size_t>(n);
      auto parts = splitByTilt(map, segments[k].cells, split);
      if (parts.size() == 1 && parts.front().size() == segments[k].cells.size()) {
        pieces[k].push_back(std::move(segments[k]));
        return;
      }
      for (auto& cells : parts) {
        Segment piece;
        piece.cells = std::move(cells);
        if (fitSegment(piece)) pieces[k].push_back(std::move(piece));
      }
    });
    segments.clear();
    for (auto& list : pieces)
      for (auto& piece : list) segments.push_back(std::move(piece));
  }
  // Segment ids and the label layer from the segment list.
  auto relabel = [&] {
    std::fill(label, label + N, -1);
    for (std::size_t k = 0; k < segments.size(); ++k) {
      segments[k].id = static_cast<int>(k);
      for (const auto& p : segments[k].cells) label[static_cast<std::size_t>(p.x()) * C + p.y()] = static_cast<int>(k);
    }
  };
  relabel();

  // 4b. Thin tongues of a segment (narrower than the contact patch) hold no foot, but they can hold the
  // edge of another top: the cells along a fused top's edge have windows that straddle the
  // edge, so their normals tilt towards a neighbouring tilted face, whose segment then takes
  // them where its plane passes at their height (the far edge of a flat block beside a 15 deg
  // block that comes down to it). Tongues are released and grown over again, breadth first from
  // every segment's plane, so such a strip goes back to the top it lies on.
  {
    // Half width of the opening's square: every rectangle that holds the contact patch across
    // is a union of such squares, so no region loses the cells it needs.
    const int half = std::max(1, static_cast<int>(std::floor(0.5 * foot.contact_width_m / res + 1e-9)));
    std::vector<int> regrow;
    std::vector<char> released(segments.size(), 0);
    // Segments in parallel: each clears only its own cells' labels.
    parallelFor(static_cast<int>(segments.size()), config.threads, [&](int n) {
      const auto k = static_cast<std::size_t>(n);
      const CellMask mask = CellMask::fromCells(map.geometry, segments[k].cells);
      const CellMask bulk = opened(mask, half);
      for (const auto& p : segments[k].cells) {
        const int mr = p.x() - mask.row0, mc = p.y() - mask.col0;
        if (!bulk.at(mr, mc)) {
          label[static_cast<std::size_t>(p.x()) * C + p.y()] = -1;
          released[k] = 1;
        }
      }
    });
    if (std::any_of(released.begin(), released.end(), [](char x) { return x != 0; })) {
      std::vector<Plane> planes(segments.size());
      for (std::size_t k = 0; k < segments.size(); ++k) planes[k] = segments[k].fit.plane;
      for (std::size_t k = 0; k < segments.size(); ++k)
        for (const auto& p : segments[k].cells) {
          const std::size_t i = static_cast<std::size_t>(p.x()) * C + p.y();
          if (label[i] == static_cast<int>(k) && frontier(p.x(), p.y())) regrow.push_back(static_cast<int>(i));
        }
      const std::size_t seeds = regrow.size();
      growOver(regrow, 0, planes);
      // Rebuild the cell lists: kept cells in their order, then the regrown ones.
      for (std::size_t k = 0; k < segments.size(); ++k) {
        auto& cells = segments[k].cells;
        cells.erase(std::remove_if(cells.begin(), cells.end(),
                                   [&](const Eigen::Vector2i& p) { return label[static_cast<std::size_t>(p.x()) * C + p.y()] != static_cast<int>(k); }),
                    cells.end());
      }
      for (std::size_t i = seeds; i < regrow.size(); ++i)
        segments[static_cast<std::size_t>(label[regrow[i]])].cells.emplace_back(regrow[i] / C, regrow[i] % C);
      for (auto& seg : segments) seg.area_m2 = static_cast<double>(seg.cells.size()) * cell_area;
      // A segment that was mostly tongue may now be below the size limit: dropped, the rest
      // renumbered (its plane is kept: the released cells were the ones off the bulk).
      const auto small = std::remove_if(segments.begin(), segments.end(),
                                        [&](const Segment& seg) { return seg.area_m2 < config.min_segment_area_m2; });
      if (small != segments.end()) {
        segments.erase(small, segments.end());
        relabel();
      }
    }
  }
  lap(out.timings.segments_ms);

  // 5-6. Convex regions per segment, foot shrinkage per yaw interval; segments in parallel,
  // largest first so the threads finish together, results in segment order.
  const ConvexPolygon2 patch = contactPatch(foot);
  std::vector<std::vector<SafeRegion>> per_segment(segments.size());
  std::vector<int> by_size(segments.size());
  for (std::size_t k = 0; k < segments.size(); ++k) by_size[k] = static_cast<int>(k);
  std::stable_sort(by_size.begin(), by_size.end(),
                   [&](int a, int b) { return segments[static_cast<std::size_t>(a)].cells.size() > segments[static_cast<std::size_t>(b)].cells.size(); });
  parallelFor(static_cast<int>(segments.size()), config.threads, [&](int n) {
    const auto k = static_cast<std::size_t>(by_size[static_cast<std::size_t>(n)]);
    per_segment[k] = segmentRegions(map, segments[k], config, patch, shape);
  });
  for (std::size_t k = 0; k < segments.size(); ++k)
    for (SafeRegion& region : per_segment[k]) {
      region.id = static_cast<int>(out.regions.regions.size());
      out.regions.regions.push_back(std::move(region));
      out.region_segment.push_back(static_cast<int>(k));
    }
  out.segments = std::move(segments);
  lap(out.timings.regions_ms);
  out.timings.total_ms = std::chrono::duration<double, std::milli>(t_last - t_start).count();
  if (out.regions.regions.empty()) log().warn("segmentation: no steppable region found in the {} x {} heightmap", R, C);
  return out;
}

}  // namespace footfall::terrain
