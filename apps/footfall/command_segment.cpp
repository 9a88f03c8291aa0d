// footfall segment: heightmap -> safe convex regions (regions.json, optional overlay PNG).
// footfall eval regions: regions against the ground truth of a simulated course.
// footfall bench segmentation: time and safety against the paper's PCL pipeline.

#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli.hpp"
#include "footfall/autonomy/navigation.hpp"
#include "footfall/closedloop/course_truth.hpp"
#include "footfall/core/error.hpp"
#include "footfall/core/json.hpp"
#include "footfall/core/log.hpp"
#include "footfall/io/heightmap_io.hpp"
#include "footfall/io/regions_json.hpp"
#include "footfall/sim/reference_path.hpp"
#include "footfall/sim/world.hpp"
#include "footfall/terrain/benchmark.hpp"
#include "footfall/terrain/evaluation.hpp"
#include "footfall/terrain/regions.hpp"
#include "footfall/terrain/segmentation.hpp"

namespace footfall::cli {
namespace {

namespace fs = std::filesystem;

void refuseToOverwriteInput(const fs::path& out, const fs::path& input, const char* what) {
  std::error_code ec;
  if (fs::exists(out, ec) && fs::exists(input, ec) && fs::equivalent(out, input, ec))
    fail(ErrorCategory::Input, "{} '{}' is the input file; refusing to overwrite it", what, out.string());
}

/// Heightmap in grey (low dark), segments tinted, region polygons outlined, foot-centre sets
/// at mid-yaw in white; +y up. At least 2 px per cell for small maps.
cv::Mat renderOverlay(const Heightmap& map, const terrain::SegmentationResult& seg) {
  const int R = map.geometry.rows, C = map.geometry.cols;
  const int scale = std::max(1, std::min(4, 800 / std::max(R, C)));
  float zmin = std::numeric_limits<float>::infinity(), zmax = -zmin;
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < C; ++c)
      if (std::isfinite(map.height(r, c))) {
        zmin = std::min(zmin, map.height(r, c));
        zmax = std::max(zmax, map.height(r, c));
      }
  cv::Mat img(R * scale, C * scale, CV_8UC3, cv::Scalar(40, 0, 40));
  auto colour = [](int id) {
    const unsigned h = static_cast<unsigned>(id) * 2654435761u;
    return cv::Vec3b(static_cast<uchar>(80 + (h & 0x7f)), static_cast<uchar>(80 + ((h >> 8) & 0x7f)), static_cast<uchar>(80 + ((h >> 16) & 0x7f)));
  };
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < C; ++c) {
      const float z = map.height(r, c);
      if (!std::isfinite(z)) continue;
      const double g = zmax > zmin ? (z - zmin) / (zmax - zmin) : 0.5;
      cv::Vec3b px(static_cast<uchar>(40 + 150 * g), static_cast<uchar>(40 + 150 * g), static_cast<uchar>(40 + 150 * g));
      const int label = seg.labels.size() ? seg.labels(r, c) : -1;
      if (label >= 0) {
        const cv::Vec3b k = colour(label);
        for (int i = 0; i < 3; ++i) px[i] = static_cast<uchar>(0.5 * px[i] + 0.5 * k[i]);
      }
      cv::rectangle(img, cv::Rect(c * scale, (R - 1 - r) * scale, scale, scale), cv::Scalar(px[0], px[1], px[2]), cv::FILLED);
    }
  auto toPixel = [&](const Eigen::Vector2d& p) {
    const Eigen::Vector2d q = (p - map.geometry.origin) / map.geometry.resolution_m * scale;
    return cv::Point(static_cast<int>(std::lround(q.x())), static_cast<int>(std::lround(R * scale - q.y())));
  };
  auto outline = [&](const ConvexPolygon2& poly, const cv::Scalar& c, int thickness) {
    std::vector<cv::Point> pts;
    for (const auto& v : poly.vertices()) pts.push_back(toPixel(v));
    if (pts.size() >= 3) cv::polylines(img, std::vector<std::vector<cv::Point>>{pts}, true, c, thickness, cv::LINE_AA);
  };
  for (const auto& region : seg.regions.regions) {
    outline(region.polygon, cv::Scalar(0, 200, 255), 2);
    outline(terrain::footCentreSet({region.A, region.b}, 0.5 * (region.yaw_min_rad + region.yaw_max_rad)), cv::Scalar(255, 255, 255), 1);
  }
  return img;
}

void registerSegment(CLI::App& app, Context& context) {
  struct Args {
    ConfigSources sources;
    std::string heightmap, out, overlay, shape = "inner";
    std::vector<double> window;
  };
  auto a = std::make_shared<Args>();
  a->sources.robot = "atlas";
  auto* cmd = app.add_subcommand("segment", "safe convex footstep regions from a heightmap (regions.json)");
  cmd->add_option("HEIGHTMAP", a->heightmap, "heightmap YAML sidecar (docs/formats.md)")->required();
  cmd->add_option("--out", a->out, "regions.json to write")->required();
  cmd->add_option("--overlay", a->overlay, "also draw the segments and regions over the heightmap (PNG)");
  cmd->add_option("--shape", a->shape, "inner: convex regions inside each segment; hull: the paper's convex hull (baseline)")
      ->check(CLI::IsMember({"inner", "hull"}));
  cmd->add_option("--window", a->window,
                  "segment only the cells inside xmin,ymin,xmax,ymax of the map frame (as a walk's replanning reads it)")
      ->delimiter(',')
      ->expected(4);
  addConfigOptions(*cmd, a->sources);
  cmd->callback([&context, a] {
    context.action = [a] {
      const Config cfg = loadConfig(a->sources);
      refuseToOverwriteInput(a->out, a->heightmap, "--out");
      if (!a->overlay.empty()) refuseToOverwriteInput(a->overlay, a->heightmap, "--overlay");
      Heightmap map = io::readHeightmap(a->heightmap);
      if (!a->window.empty()) {
        const auto& w = a->window;
        for (double v : w)
          if (!std::isfinite(v)) fail(ErrorCategory::Input, "--window: values must be finite");
        if (!(w[2] > w[0] && w[3] > w[1])) fail(ErrorCategory::Input, "--window needs xmin < xmax and ymin < ymax");
        const autonomy::MapWindow window{{w[0], w[1]}, {w[2], w[3]}};
        if (autonomy::cropGeometry(map.geometry, window).rows == 0) {
          const GridGeometry& g = map.geometry;
          fail(ErrorCategory::Input, "--window {},{},{},{} does not overlap the map (x {:.2f}..{:.2f}, y {:.2f}..{:.2f})", w[0], w[1],
               w[2], w[3], g.origin.x(), g.origin.x() + g.cols * g.resolution_m, g.origin.y(), g.origin.y() + g.rows * g.resolution_m);
        }
        map = autonomy::cropToWindow(map, window);
      }
      const auto t0 = std::chrono::steady_clock::now();
      const auto seg = terrain::segmentTerrain(map, cfg.terrain, cfg.robot.foot,
                                               a->shape == "hull" ? terrain::RegionShape::ConvexHull : terrain::RegionShape::Inner);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      io::writeRegions(a->out, seg.regions);
      if (!a->overlay.empty()) {
        bool ok = false;
        try {
          ok = cv::imwrite(a->overlay, renderOverlay(map, seg));
        } catch (const cv::Exception& e) {
          fail(ErrorCategory::Io, "cannot write '{}': {}", a->overlay, e.what());
        }
        if (!ok) fail(ErrorCategory::Io, "cannot write '{}'", a->overlay);
      }
      double area = 0.0;
      for (const auto& r : seg.regions.regions) area += r.area_m2;
      std::cout << fmt::format("{} regions ({:.3f} m^2) from {} planar segments in {:.1f} ms -> {}\n", seg.regions.regions.size(),
                               area, seg.segments.size(), ms, a->out);
      return 0;
    };
  });
}

void registerEvalRegions(CLI::App& app, Context& context) {
  struct Args {
    ConfigSources sources;
    std::string regions, course, truth, json;
    int seed = 1;
    double spacing_m = 0.01, coverage_spacing_m = 0.02, gap_tolerance_m = -1.0;
    int yaw_samples = 5;
    bool include_floor = false;
  };
  auto a = std::make_shared<Args>();
  a->sources.robot = "atlas";
  CLI::App& group = commandGroup(app, "eval", "evaluate results against ground truth");
  auto* cmd = group.add_subcommand("regions", "safe regions against a course's (or a raster's) ground truth: unsupported area, coverage, plane errors");
  cmd->add_option("REGIONS", a->regions, "regions.json")->required();
  auto* course_opt = cmd->add_option("--course", a->course, "course preset name or course YAML");
  cmd->add_option("--seed", a->seed, "seed of a generated (random) course");
  auto* truth_opt = cmd->add_option("--truth", a->truth,
                                    "instead of --course: a ground-truth heightmap YAML in the regions' frame "
                                    "(e.g. a walk's --save-maps replan_NNNN.truth.heightmap.yaml)");
  course_opt->excludes(truth_opt);
  truth_opt->excludes(course_opt);
  cmd->add_option("--json", a->json, "also write the figures as JSON");
  cmd->add_option("--spacing", a->spacing_m, "foot-centre sampling inside each region, m");
  cmd->add_option("--coverage-spacing", a->coverage_spacing_m, "sampling of the truly steppable area, m");
  cmd->add_option("--yaw-samples", a->yaw_samples, "yaws sampled over each yaw interval");
  cmd->add_option("--gap-tolerance", a->gap_tolerance_m,
                  "cracks narrower than this (m) do not count as unsupported; default one cell (--spacing), 0 = strict");
  cmd->add_flag("--include-floor", a->include_floor, "count the floor as steppable area for coverage");
  addConfigOptions(*cmd, a->sources);
  cmd->callback([&context, a] {
    context.action = [a] {
      if (a->course.empty() == a->truth.empty()) fail(ErrorCategory::Input, "eval regions needs one of --course or --truth");
      ConfigSources sources = a->sources;
      if (!a->course.empty()) {
        sources.overrides.push_back("sim.course=" + a->course);
        sources.overrides.push_back(fmt::format("sim.seed={}", a->seed));
      }
      const Config cfg = loadConfig(sources);
      if (!(a->spacing_m > 0) || !(a->coverage_spacing_m > 0) || a->yaw_samples < 1)
        fail(ErrorCategory::Input, "--spacing and --coverage-spacing must be positive and --yaw-samples >= 1");
      const RegionSet regions = io::readRegions(a->regions);
      std::optional<sim::World> world;
      terrain::GroundTruthQuery truth;
      Eigen::Vector4d coverage_box;
      if (!a->course.empty()) {
        world.emplace(sim::loadCourse(cfg.sim.course, configDirectory() / "courses", cfg.sim.seed, cfg.sim.difficulty, cfg.robot));
        truth = closedloop::courseTruth(*world);
        coverage_box = world->course().extent;
      } else {
        auto raster = std::make_shared<const Heightmap>(io::readHeightmap(a->truth));
        const GridGeometry& g = raster->geometry;
        coverage_box = Eigen::Vector4d(g.xMin(), g.xMax(), g.yMin(), g.yMax());
        truth = terrain::rasterTruth(raster, cfg.terrain.ground_height_m, cfg.terrain.ground_tolerance_m);
      }
      terrain::RegionEvalOptions opt;
      opt.sample_spacing_m = a->spacing_m;
      opt.coverage_spacing_m = a->coverage_spacing_m;
      opt.yaw_samples = a->yaw_samples;
      opt.edge_tolerance_m = a->spacing_m;
      opt.gap_tolerance_m = a->gap_tolerance_m < 0 ? a->spacing_m : a->gap_tolerance_m;
      opt.max_slope_deg = cfg.terrain.max_slope_deg;
      opt.heading_rad = cfg.terrain.course_heading_rad;
      opt.yaw_half_range_rad = cfg.terrain.yaw_half_range_rad;
      opt.coverage_includes_floor = a->include_floor;
      opt.coverage_box = coverage_box;
      const auto e = terrain::evaluateRegions(regions, truth, terrain::contactPatch(cfg.robot.foot), opt);
      Json j = {{"regions", regions.regions.size()},
                {"foot_centre_area_m2", e.foot_centre_area_m2},
                {"unsupported_area_m2", e.unsupported_area_m2},
                {"unsupported_fraction", e.unsupported_fraction},
                {"steppable_area_m2", e.steppable_area_m2},
                {"covered_area_m2", e.covered_area_m2},
                {"coverage", e.coverage},
                {"max_normal_error_deg", e.max_normal_error_deg},
                {"max_height_error_m", std::isfinite(e.max_height_error_m) ? Json(e.max_height_error_m) : Json(nullptr)}};
      std::cout << j.dump(2) << "\n";
      if (!a->json.empty()) {
        // per region in the file only (long)
        Json per_region = Json::array();
        for (const auto& r : e.regions)
          per_region.push_back({{"id", r.region_id},
                                {"foot_centre_area_m2", r.foot_centre_area_m2},
                                {"unsupported_area_m2", r.unsupported_area_m2},
                                {"normal_error_deg", r.normal_error_deg},
                                {"height_error_m", std::isfinite(r.height_error_m) ? Json(r.height_error_m) : Json(nullptr)},
                                {"on_ground_truth", r.on_ground_truth}});
        j["per_region"] = per_region;
        writeJsonFile(a->json, j);
      }
      return 0;
    };
  });
}

void registerBenchSegmentation(CLI::App& app, Context& context) {
  struct Args {
    std::string json;
    int repeats = 21, threads = 2;
    bool footfall_only = false;
  };
  auto a = std::make_shared<Args>();
  auto& bench = commandGroup(app, "bench", "benchmarks");
  auto* cmd = bench.add_subcommand("segmentation",
                                   "segmentation of a 4 x 4 m map at 1 cm: footfall vs the paper's PCL pipeline (time, unsupported area)");
  cmd->add_option("--json", a->json, "write footfall_ms_p50, pcl_ms_p50, speedup, *_unsupported_fraction (+ details)");
  cmd->add_option("--repeats", a->repeats, "timed runs per pipeline")->default_str("21")->check(CLI::Range(1, 1000));
  cmd->add_option("--threads", a->threads, "worker threads of both pipelines")->default_str("2")->check(CLI::Range(1, 64));
  cmd->add_flag("--footfall-only", a->footfall_only, "skip the PCL peer even when it is built");
  cmd->callback([&context, a] {
    context.action = [a] {
      const fs::path peer = a->footfall_only ? fs::path{} : peerBenchExecutable("bench_segmentation_pcl");
      if (!peer.empty()) {
        // The peer executable runs both pipelines interleaved on the same scene (PCL's headers
        // stay out of the library and the CLI).
        std::vector<std::string> args{"--repeats", std::to_string(a->repeats), "--threads", std::to_string(a->threads)};
        if (!a->json.empty()) args.insert(args.end(), {"--json", a->json});
        return runPeerBench(peer, args);
      }
      if (!a->footfall_only)
        log().warn("bench segmentation: the PCL peer (bench/bench_segmentation_pcl) is not built (libpcl-dev, scripts/install-deps.sh "
                   "--with-peers); footfall only");
      terrain::SegmentationBenchOptions o;
      o.repeats = a->repeats;
      o.threads = a->threads;
      const auto scene = terrain::segmentationBenchScene(o);
      const auto ours = terrain::benchFootfallSegmentation(scene, o);
      std::cout << fmt::format("footfall: {:.2f} ms p50, {} regions, unsupported {:.4f} m^2 ({:.4f}), coverage {:.3f} on a {} x {} map, {} threads\n",
                               ours.ms_p50, ours.regions, ours.unsupported_area_m2, ours.unsupported_fraction, ours.coverage,
                               scene.map.geometry.rows, scene.map.geometry.cols, o.threads);
      if (!a->json.empty()) writeJsonFile(a->json, terrain::segmentationBenchJson(scene, o, ours, nullptr));
      return 0;
    };
  });
}

}  // namespace

void registerSegmentCommands(CLI::App& app, Context& context) {
  registerSegment(app, context);
  registerEvalRegions(app, context);
  registerBenchSegmentation(app, context);
}

}  // namespace footfall::cli
