#pragma once
// PNG figures of a run (OpenCV + cairo): the paper's Fig. 4 (heightmap difference to ground
// truth, stereo and LIDAR), Fig. 5 (height-error histograms with mean and std), per-stage
// latency bars, the liftoff -> plan latency CDF, and a top-down overlay of regions and steps.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "footfall/core/json.hpp"
#include "footfall/io/run_record.hpp"

namespace footfall::report {

struct Figure {
  std::string name;               ///< file name, e.g. "height_error_histogram_stereo.png"
  std::string title;
  std::vector<std::uint8_t> png;  ///< encoded PNG
  Json values = Json::object();   ///< the numbers printed on the figure (figures.json)
};

struct FigureOptions {
  int width_px = 1000;
  int height_px = 640;
  double error_range_m = 0.05;      ///< difference maps saturate at +- this
  double histogram_range_m = 0.06;  ///< histograms cover [-range, range]
  int histogram_bins = 60;
};

/// Renders every figure the record has data for (difference maps and histograms need the
/// ground-truth heightmap; latency figures need replannings or stage timings).
std::vector<Figure> renderFigures(const io::RunRecord& record, const FigureOptions& options = {});

/// Writes `dir`/<name>.png for each figure and `dir`/figures.json (name, title, printed values).
/// Returns the figures written.
std::vector<Figure> writeFigures(const io::RunRecord& record, const std::filesystem::path& dir,
                                 const FigureOptions& options = {});

}  // namespace footfall::report
