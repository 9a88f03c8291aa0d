#pragma once
// Height error of a heightmap against ground truth (DESIGN.md §7: mean, std, p95 and coverage
// inside the footstep regions), the statistic behind the paper's Fig. 4 and Fig. 5.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "footfall/core/heightmap.hpp"
#include "footfall/core/region.hpp"

namespace footfall::eval {

/// Cell mask over a grid (row-major, rows x cols); nonzero = selected.
using GridMask = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Cells of `geometry` whose centre lies inside the polygon of at least one region.
GridMask regionMask(const GridGeometry& geometry, const RegionSet& regions);

/// The cells over which a run's map error is reported (metrics.json map_error_m and the
/// report's histograms): regionMask() when the set has regions, otherwise every cell (a run
/// without regions, e.g. mapping only, is judged over the whole map).
GridMask mapErrorMask(const GridGeometry& geometry, const RegionSet& regions);

/// map - ground truth per cell of `map`'s grid; NaN where either is unknown. The ground truth
/// is looked up at the cell centres, so the two grids need not match.
GridLayer heightDifference(const Heightmap& map, const Heightmap& ground_truth);

struct HeightErrorStats {
  double mean_m = 0.0;      ///< signed mean of map - ground truth
  double std_m = 0.0;       ///< population standard deviation
  double rmse_m = 0.0;
  double p95_abs_m = 0.0;   ///< 95th percentile of |error|
  double max_abs_m = 0.0;
  double coverage = 0.0;    ///< cells with an error / cells in the mask with known ground truth
  std::size_t cells = 0;    ///< cells that entered the statistics
};

/// Signed errors (map - ground truth) of the cells selected by `mask` (null = all cells) where
/// both heights are known. `mask` must have the map's grid size (Error(Input) otherwise).
std::vector<double> heightErrors(const Heightmap& map, const Heightmap& ground_truth, const GridMask* mask = nullptr);

/// Statistics of heightErrors(); all zero (cells = 0) when no cell qualifies.
HeightErrorStats heightErrorStats(const Heightmap& map, const Heightmap& ground_truth, const GridMask* mask = nullptr);

/// Mean, population std, |.| p95 and max of a list of signed errors.
HeightErrorStats summarizeErrors(const std::vector<double>& errors);

}  // namespace footfall::eval
