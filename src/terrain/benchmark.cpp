#include "footfall/terrain/benchmark.hpp"

#include <chrono>
#include <algorithm>
#include <cmath>
#include <thread>

#include "footfall/core/error.hpp"
#include "footfall/core/profiler.hpp"
#include "footfall/core/robot.hpp"
#include "footfall/terrain/evaluation.hpp"
#include "footfall/terrain/segmentation.hpp"

namespace footfall::terrain {

SegmentationBenchScene segmentationBenchScene(const SegmentationBenchOptions& options) {
  if (options.repeats < 1) fail(ErrorCategory::Input, "segmentation benchmark: repeats must be >= 1, got {}", options.repeats);
  if (options.threads < 1) fail(ErrorCategory::Input, "segmentation benchmark: threads must be >= 1, got {}", options.threads);
  SegmentationBenchScene s;
  s.field = cinderBlockCourse(4.0, 5, options.seed);  // 4 m of rows, 5 lanes of 0.8 m: a 4 x 4 m field
  GridGeometry g;
  g.origin = Eigen::Vector2d(0.005, -0.395);  // cell boundaries meet the block edges
  g.resolution_m = 0.01;
  g.rows = 400;
  g.cols = 400;
  s.map = s.field.rasterize(g, 1e-6f, 20);
  s.config.remove_ground = true;  // the paper removed the floor
  s.config.threads = options.threads;
  return s;
}

void evaluatePipeline(PipelineFigures& f, const RegionSet& regions, const SegmentationBenchScene& scene,
                      const SegmentationBenchOptions& options) {
  f.ms_p50 = percentile(f.run_ms, 0.5);
  f.regions = static_cast<int>(regions.regions.size());
  RegionEvalOptions opt;
  opt.sample_spacing_m = options.eval_spacing_m;
  opt.coverage_spacing_m = options.eval_spacing_m;
  opt.yaw_samples = options.eval_yaw_samples;
  const GridGeometry& g = scene.map.geometry;
  opt.coverage_box = Eigen::Vector4d(g.xMin(), g.xMax(), g.yMin(), g.yMax());
  opt.heading_rad = scene.config.course_heading_rad;
  opt.yaw_half_range_rad = scene.config.yaw_half_range_rad;
  const RegionSetEval e = evaluateRegions(regions, scene.field.query(), contactPatch(FootConfig{}), opt);
  f.unsupported_area_m2 = e.unsupported_area_m2;
  f.unsupported_fraction = e.unsupported_fraction;
  f.coverage = e.coverage;
  f.max_normal_error_deg = e.max_normal_error_deg;
  f.max_height_error_m = e.max_height_error_m;
}

PipelineFigures benchFootfallSegmentation(const SegmentationBenchScene& scene, const SegmentationBenchOptions& options) {
  PipelineFigures f;
  f.name = "footfall";
  SegmentationResult result;
  for (int i = 0; i < options.repeats; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    result = segmentTerrain(scene.map, scene.config, FootConfig{});
    f.run_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  evaluatePipeline(f, result.regions, scene, options);
  return f;
}

namespace {

nlohmann::json figuresJson(const PipelineFigures& f) {
  return {{"ms_p50", f.ms_p50},
          {"ms_min", *std::min_element(f.run_ms.begin(), f.run_ms.end())},
          {"runs", f.run_ms.size()},
          {"regions", f.regions},
          {"unsupported_area_m2", f.unsupported_area_m2},
          {"unsupported_fraction", f.unsupported_fraction},
          {"coverage", f.coverage},
          {"max_normal_error_deg", f.max_normal_error_deg},
          {"max_height_error_m", f.max_height_error_m}};
}

}  // namespace

nlohmann::json segmentationBenchJson(const SegmentationBenchScene& scene, const SegmentationBenchOptions& options,
                                     const PipelineFigures& footfall, const PipelineFigures* pcl) {
  nlohmann::json j;
  j["footfall_ms_p50"] = footfall.ms_p50;
  j["footfall_unsupported_fraction"] = footfall.unsupported_fraction;
  j["pcl_ms_p50"] = pcl ? nlohmann::json(pcl->ms_p50) : nlohmann::json(nullptr);
  j["pcl_unsupported_fraction"] = pcl ? nlohmann::json(pcl->unsupported_fraction) : nlohmann::json(nullptr);
  j["speedup"] = pcl && footfall.ms_p50 > 0 ? nlohmann::json(pcl->ms_p50 / footfall.ms_p50) : nlohmann::json(nullptr);
  j["footfall"] = figuresJson(footfall);
  if (pcl) j["pcl"] = figuresJson(*pcl);
  j["map"] = {{"rows", scene.map.geometry.rows},
              {"cols", scene.map.geometry.cols},
              {"resolution_m", scene.map.geometry.resolution_m},
              {"blocks", scene.field.blocks.size()},
              {"seed", options.seed}};
  j["threads"] = options.threads;
  j["hardware_threads"] = std::thread::hardware_concurrency();
  return j;
}

}  // namespace footfall::terrain
