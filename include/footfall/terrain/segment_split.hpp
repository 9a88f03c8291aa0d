#pragma once
// Splitting a segment whose faces differ in tilt.
//
// Region growing against a running plane joins faces whose planes differ by less than the
// height noise can show over a cell: on a fused map (sigma ~5 mm) a block tilted 2 deg beside
// flat ones stays within the distance tolerance all along, and the segment's plane then fits
// neither face (a foot on the tilted block commanded ~2 deg off). Over a whole block top the
// difference is plain, so the segment is tested as a whole: cut along grid rows or columns
// (recursively) where a slab and the rest, or the two sides of one cut, have least-squares
// planes whose normals differ by at least `min_normal_difference_deg`, and the cut explains
// enough of the segment's residual.

#include <vector>

#include <Eigen/Core>

#include "footfall/core/heightmap.hpp"

namespace footfall::terrain {

struct SegmentSplitOptions {
  double min_normal_difference_deg = 1.5;  ///< sides closer in tilt stay one segment; 0 = never split
  /// The cut must remove at least this fraction of the segment's squared residual (a cut
  /// through a noisy flat top removes a few per cent at most).
  double min_residual_reduction = 0.15;
  double min_piece_area_m2 = 0.02;  ///< each side at least this large...
  double min_piece_extent_m = 0.15; ///< ...and this deep across the cut (a well-determined plane)
  double rim_margin_m = 0.03;       ///< planes are fitted to the cells at least this far inside the segment
  /// Each side needs this much of such interior: the plane of a fused patch smaller than about
  /// 0.2 x 0.2 m is off by several degrees (low-frequency map error), so its tilt proves nothing.
  double min_interior_area_m2 = 0.04;
  double max_slab_width_m = 0.6;    ///< widest slab cut out between two parts of the rest (a block)
  int max_depth = 6;                ///< levels of the partition
};

/// The pieces of `cells` ((row, col) of `map`, all with finite heights): each 4-connected, cells
/// in their input order. One piece (the input) where no cut qualifies; connected remnants
/// smaller than min_piece_area_m2 are left out.
std::vector<std::vector<Eigen::Vector2i>> splitByTilt(const Heightmap& map, const std::vector<Eigen::Vector2i>& cells,
                                                      const SegmentSplitOptions& options = {});

}  // namespace footfall::terrain
