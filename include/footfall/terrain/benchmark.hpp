#pragma once
// The segmentation benchmark's scene and figures (issue acceptance: <= 10 ms for a 4 x 4 m map
// at 1 cm cells on 2 cores, side by side with the paper's PCL pipeline). The footfall half runs
// here; bench/segmentation_pcl.cpp adds the PCL peer on the same scene, and both halves are
// judged by the same evaluation against the analytic ground truth.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "footfall/core/region.hpp"
#include "footfall/terrain/block_field.hpp"
#include "footfall/terrain/config.hpp"

namespace footfall::terrain {

struct SegmentationBenchOptions {
  int repeats = 21;          ///< timed runs per pipeline (p50 reported)
  int threads = 2;           ///< worker threads of both pipelines
  unsigned seed = 6;         ///< cinder-block field
  double eval_spacing_m = 0.02;  ///< foot-centre and coverage grid of the evaluation
  int eval_yaw_samples = 5;
};

/// 4 x 4 m cinder-block field (5 lanes of 0.8 m, 4 m long) rasterized at 1 cm, with the
/// configuration both pipelines use (floor removed, as in the paper).
struct SegmentationBenchScene {
  BlockField field;
  Heightmap map;
  TerrainConfig config;
};
SegmentationBenchScene segmentationBenchScene(const SegmentationBenchOptions& options);

struct PipelineFigures {
  std::string name;
  std::vector<double> run_ms;  ///< wall time of every timed run
  double ms_p50 = 0.0;
  int regions = 0;
  double unsupported_area_m2 = 0.0;
  double unsupported_fraction = 0.0;
  double coverage = 0.0;
  double max_normal_error_deg = 0.0;
  double max_height_error_m = 0.0;
};

/// Times and evaluates this project's segmentation (inner regions) on the scene.
PipelineFigures benchFootfallSegmentation(const SegmentationBenchScene& scene, const SegmentationBenchOptions& options);

/// Fills the figures of a pipeline's last region set and run times (shared by both pipelines).
void evaluatePipeline(PipelineFigures& figures, const RegionSet& regions, const SegmentationBenchScene& scene,
                      const SegmentationBenchOptions& options);

/// The benchmark's JSON: footfall_ms_p50, pcl_ms_p50, speedup, footfall_unsupported_fraction,
/// pcl_unsupported_fraction (+ details); PCL keys are null when `pcl` is null.
nlohmann::json segmentationBenchJson(const SegmentationBenchScene& scene, const SegmentationBenchOptions& options,
                                     const PipelineFigures& footfall, const PipelineFigures* pcl);

}  // namespace footfall::terrain
