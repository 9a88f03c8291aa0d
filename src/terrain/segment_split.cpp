#include "footfall/terrain/segment_split.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "footfall/core/angles.hpp"
#include "footfall/terrain/plane_moments.hpp"

namespace footfall::terrain {
namespace {

class Splitter {
 public:
  Splitter(const Heightmap& map, const std::vector<Eigen::Vector2i>& cells, const SegmentSplitOptions& options)
      : map_(map), cells_(cells), options_(options) {
    const double res = map.geometry.resolution_m;
    min_cells_ = std::max(3.0, std::ceil(options.min_piece_area_m2 / (res * res) - 1e-9));
    min_interior_cells_ = std::max(3.0, std::ceil(options.min_interior_area_m2 / (res * res) - 1e-9));
    min_bins_ = std::max(2, static_cast<int>(std::ceil(options.min_piece_extent_m / res - 1e-9)));
    max_slab_bins_ = std::max(min_bins_, static_cast<int>(std::ceil(options.max_slab_width_m / res - 1e-9)));
    cos_split_ = std::cos(degToRad(options.min_normal_difference_deg));
    // Coordinates relative to the first cell (metres), for well-conditioned sums.
    const Eigen::Vector2i o = cells.front();
    z0_ = map.height(o.x(), o.y());
    row0_ = o.x();
    col0_ = o.y();
    markInterior(static_cast<int>(std::ceil(options.rim_margin_m / res - 1e-9)));
  }

  std::vector<std::vector<int>> run() {
    std::vector<int> all(cells_.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
    std::vector<std::vector<int>> out;
    partition(std::move(all), 0, out);
    return out;
  }

 private:
  void point(int i, double& x, double& y, double& z) const {
    const Eigen::Vector2i& p = cells_[static_cast<std::size_t>(i)];
    const double res = map_.geometry.resolution_m;
    x = (p.y() - col0_) * res;
    y = (p.x() - row0_) * res;
    z = static_cast<double>(map_.height(p.x(), p.y())) - z0_;
  }

  void partition(std::vector<int> piece, int depth, std::vector<std::vector<int>>& out) const {
    if (depth >= options_.max_depth || static_cast<double>(piece.size()) < 2 * min_cells_) {
      out.push_back(std::move(piece));
      return;
    }
    PlaneMoments total;
    for (int i : piece) {
      double x, y, z;
      if (!interior_[static_cast<std::size_t>(i)]) continue;
      point(i, x, y, z);
      total.add(Eigen::Vector3d(x, y, z));
    }
    const auto whole = total.heightFit();
    if (!whole || !(whole->sse > 0)) {
      out.push_back(std::move(piece));
      return;
    }
    // The best cut over both axes: one cut (two sides) or two (a slab across the segment and
    // the rest on both sides of it: a tilted block in a row of flat ones, which no single cut
    // isolates). Every part at least min_bins_ deep, the slab's and the rest's normals at least
    // the split angle apart, the largest residual reduction.
    int best_axis = -1, best_from = 0, best_to = 0;
    double best_sse = whole->sse;
    for (int axis = 0; axis < 2; ++axis) {
      int lo = 0, hi = 0;
      bool first = true;
      for (int i : piece) {
        const int v = cells_[static_cast<std::size_t>(i)][axis];
        lo = first ? v : std::min(lo, v);
        hi = first ? v : std::max(hi, v);
        first = false;
      }
      const int bins = hi - lo + 1;
      if (bins < 2 * min_bins_) continue;
      // prefix[j]: sums of bins 0 .. j-1.
      std::vector<PlaneMoments> prefix(static_cast<std::size_t>(bins) + 1);
      for (int i : piece) {
        if (!interior_[static_cast<std::size_t>(i)]) continue;
        double x, y, z;
        point(i, x, y, z);
        prefix[static_cast<std::size_t>(cells_[static_cast<std::size_t>(i)][axis] - lo) + 1].add(Eigen::Vector3d(x, y, z));
      }
      for (std::size_t k = 1; k < prefix.size(); ++k) prefix[k].add(prefix[k - 1]);
      // Slab = bins from .. to-1; the parts of the rest are empty or min_bins_ deep.
      for (int from = 0; from + min_bins_ <= bins; from = from == 0 ? min_bins_ : from + 1) {
        const int to_max = from == 0 ? bins - min_bins_ : std::min(bins, from + max_slab_bins_);
        for (int to = from + min_bins_; to <= to_max; to = to == bins - min_bins_ ? bins : to + 1) {
          if (from == 0 && to == bins) continue;
          if (to < bins && bins - to < min_bins_) continue;
          const PlaneMoments slab = prefix[static_cast<std::size_t>(to)].minus(prefix[static_cast<std::size_t>(from)]);
          const PlaneMoments rest = total.minus(slab);
          if (slab.n < min_interior_cells_ || rest.n < min_interior_cells_) continue;
          const auto fs = slab.heightFit(), fr = rest.heightFit();
          if (!fs || !fr || fs->normal.dot(fr->normal) > cos_split_) continue;
          const double sse = fs->sse + fr->sse;
          if (sse < best_sse) {
            best_sse = sse;
            best_axis = axis;
            best_from = lo + from;
            best_to = lo + to;
          }
        }
      }
    }
    if (best_axis < 0 || whole->sse - best_sse < options_.min_residual_reduction * whole->sse) {
      out.push_back(std::move(piece));
      return;
    }
    std::vector<int> slab, rest;
    for (int i : piece) {
      const int v = cells_[static_cast<std::size_t>(i)][best_axis];
      (v >= best_from && v < best_to ? slab : rest).push_back(i);
    }
    for (auto* side : {&slab, &rest})
      for (auto& component : components(*side))
        if (static_cast<double>(component.size()) >= min_cells_) partition(std::move(component), depth + 1, out);
  }

  /// Cells at least `margin` cells inside the segment (every cell of the square around them a
  /// member): the planes are fitted to these only, since a fused top's rim sags over a few
  /// centimetres, and a strip of sag would otherwise look like a face of its own.
  void markInterior(int margin) {
    interior_.assign(cells_.size(), 1);
    if (margin <= 0) return;
    int r0 = cells_[0].x(), r1 = r0, c0 = cells_[0].y(), c1 = c0;
    for (const auto& p : cells_) r0 = std::min(r0, p.x()), r1 = std::max(r1, p.x()), c0 = std::min(c0, p.y()), c1 = std::max(c1, p.y());
    const int h = r1 - r0 + 1, w = c1 - c0 + 1;
    // Summed-area table of membership, one row and column of padding.
    std::vector<int> sat(static_cast<std::size_t>(h + 1) * (w + 1), 0);
    auto at = [&](int r, int c) -> int& { return sat[static_cast<std::size_t>(r) * (w + 1) + c]; };
    for (const auto& p : cells_) at(p.x() - r0 + 1, p.y() - c0 + 1) = 1;
    for (int r = 1; r <= h; ++r)
      for (int c = 1; c <= w; ++c) at(r, c) += at(r - 1, c) + at(r, c - 1) - at(r - 1, c - 1);
    const int full = (2 * margin + 1) * (2 * margin + 1);
    for (std::size_t i = 0; i < cells_.size(); ++i) {
      const int r = cells_[i].x() - r0, c = cells_[i].y() - c0;
      if (r < margin || c < margin || r + margin >= h || c + margin >= w) {
        interior_[i] = 0;
        continue;
      }
      const int count = at(r + margin + 1, c + margin + 1) - at(r - margin, c + margin + 1) - at(r + margin + 1, c - margin) + at(r - margin, c - margin);
      interior_[i] = count == full;
    }
  }

  /// 4-connected components of a cell subset, each in input order, ordered by first cell.
  std::vector<std::vector<int>> components(const std::vector<int>& piece) const {
    std::vector<std::vector<int>> out;
    if (piece.empty()) return out;
    int r0 = cells_[static_cast<std::size_t>(piece[0])].x(), r1 = r0, c0 = cells_[static_cast<std::size_t>(piece[0])].y(), c1 = c0;
    for (int i : piece) {
      const Eigen::Vector2i& p = cells_[static_cast<std::size_t>(i)];
      r0 = std::min(r0, p.x()), r1 = std::max(r1, p.x()), c0 = std::min(c0, p.y()), c1 = std::max(c1, p.y());
    }
    const int w = c1 - c0 + 1;
    const std::size_t area = static_cast<std::size_t>(r1 - r0 + 1) * static_cast<std::size_t>(w);
    std::vector<int> slot(area, -1);  // position in `piece`
    for (std::size_t k = 0; k < piece.size(); ++k) {
      const Eigen::Vector2i& p = cells_[static_cast<std::size_t>(piece[k])];
      slot[static_cast<std::size_t>(p.x() - r0) * w + (p.y() - c0)] = static_cast<int>(k);
    }
    std::vector<int> component(piece.size(), -1);
    std::vector<std::size_t> queue;
    int count = 0;
    for (std::size_t k = 0; k < piece.size(); ++k) {
      if (component[k] >= 0) continue;
      component[k] = count;
      queue.assign(1, k);
      for (std::size_t head = 0; head < queue.size(); ++head) {
        const Eigen::Vector2i& p = cells_[static_cast<std::size_t>(piece[queue[head]])];
        const int dr[4] = {-1, 1, 0, 0}, dc[4] = {0, 0, -1, 1};
        for (int d = 0; d < 4; ++d) {
          const int rr = p.x() + dr[d] - r0, cc = p.y() + dc[d] - c0;
          if (rr < 0 || cc < 0 || rr > r1 - r0 || cc >= w) continue;
          const int q = slot[static_cast<std::size_t>(rr) * w + cc];
          if (q < 0 || component[static_cast<std::size_t>(q)] >= 0) continue;
          component[static_cast<std::size_t>(q)] = count;
          queue.push_back(static_cast<std::size_t>(q));
        }
      }
      ++count;
    }
    out.resize(static_cast<std::size_t>(count));
    for (std::size_t k = 0; k < piece.size(); ++k) out[static_cast<std::size_t>(component[k])].push_back(piece[k]);
    return out;
  }

  const Heightmap& map_;
  const std::vector<Eigen::Vector2i>& cells_;
  SegmentSplitOptions options_;
  double min_cells_ = 3;
  double min_interior_cells_ = 3;
  int min_bins_ = 2;
  int max_slab_bins_ = 2;
  double cos_split_ = 1.0;
  double z0_ = 0.0;
  int row0_ = 0, col0_ = 0;
  std::vector<char> interior_;
};

}  // namespace

std::vector<std::vector<Eigen::Vector2i>> splitByTilt(const Heightmap& map, const std::vector<Eigen::Vector2i>& cells,
                                                      const SegmentSplitOptions& options) {
  if (cells.empty()) return {};
  if (!(options.min_normal_difference_deg > 0)) return {cells};
  const auto pieces = Splitter(map, cells, options).run();
  std::vector<std::vector<Eigen::Vector2i>> out;
  out.reserve(pieces.size());
  for (const auto& piece : pieces) {
    auto& o = out.emplace_back();
    o.reserve(piece.size());
    for (int i : piece) o.push_back(cells[static_cast<std::size_t>(i)]);
  }
  return out;
}

}  // namespace footfall::terrain
