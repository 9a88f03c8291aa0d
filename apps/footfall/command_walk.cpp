// footfall walk: the main job — a closed-loop walk over a simulated course.

#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "cli.hpp"
#include "footfall/closedloop/batch.hpp"
#include "footfall/closedloop/walk.hpp"
#include "footfall/core/error.hpp"
#include "footfall/core/log.hpp"
#include "footfall/core/progress.hpp"
#include "footfall/sim/reference_path.hpp"

namespace footfall::cli {
namespace {

struct WalkArgs {
  ConfigSources sources;
  std::string course;
  int seed = -1;
  std::string perception = "stereo";
  std::string out = "out/walk";
  std::vector<double> goal;
  bool realtime = false;
  bool batch = false;
  std::string courses;
  std::string seeds;
  std::string perceptions;
  std::string save_maps;
};

// On the wall clock the walk starts from the realtime preset (configs/walk/realtime.yaml).
Config loadWalkConfig(const WalkArgs& args) {
  Config config = loadConfig(args.realtime ? realtimeWalkSources(args.sources) : args.sources);
  if (args.realtime) config.autonomy.realtime = true;
  return config;
}

Eigen::Vector3d parseGoal(const std::vector<double>& g) {
  if (g.size() != 3 || !std::isfinite(g[0]) || !std::isfinite(g[1]) || !std::isfinite(g[2]))
    fail(ErrorCategory::Input, "--goal needs three finite numbers x,y,yaw");
  return {g[0], g[1], g[2]};
}

int runBatchWalks(const WalkArgs& args) {
  Config config = loadWalkConfig(args);
  config.validate();
  if (!args.goal.empty()) fail(ErrorCategory::Input, "--goal cannot be combined with --batch");
  if (!args.save_maps.empty()) fail(ErrorCategory::Input, "--save-maps cannot be combined with --batch");
  const auto courses = closedloop::parseNameList(args.courses.empty() ? config.sim.course : args.courses, "--courses");
  const auto seeds = closedloop::parseSeedList(args.seeds.empty() ? std::to_string(config.sim.seed) : args.seeds);
  const auto perceptions = closedloop::parseNameList(args.perceptions.empty() ? args.perception : args.perceptions, "--perceptions");
  for (const auto& p : perceptions) closedloop::requirePerceptionMode(p);
  const auto runs = closedloop::batchRuns(courses, seeds, perceptions);
  closedloop::BatchOptions options;
  options.config = config;
  options.out = args.out;
  options.courses_dir = configDirectory() / "courses";
  ProgressBar bar(fmt::format("batch of {} walks", runs.size()), runs.size());
  options.on_run = [&bar](std::size_t i, std::size_t, const closedloop::BatchRow& row) {
    bar.set(i + 1);
    log().info("{} seed {} ({}): {} after {} steps, {} unsafe, {} stops", row.run.course, row.run.seed, row.run.perception,
               row.metrics.completed ? "completed" : "NOT completed", row.metrics.steps, row.metrics.unsafe_steps, row.metrics.stops);
  };
  const auto rows = closedloop::runBatch(runs, options);
  bar.finish();
  const Json summary = closedloop::batchSummaryJson(rows);
  for (const auto& g : summary["groups"])
    std::cout << fmt::format("{} ({}): {} of {} completed, {} unsafe steps, {} stops, {} late plans\n", g["course"].get<std::string>(),
                             g["perception"].get<std::string>(), g["completed"].get<int>(), g["runs"].get<int>(),
                             g["unsafe_steps"].get<int>(), g["stops"].get<int>(), g["late_plans"].get<int>());
  std::cout << fmt::format("  outputs: {}/ (summary.json, summary.md, one run folder per walk)\n", args.out);
  return 0;
}

int runWalk(const WalkArgs& args) {
  if (args.batch) return runBatchWalks(args);
  if (!args.courses.empty() || !args.seeds.empty() || !args.perceptions.empty())
    fail(ErrorCategory::Input, "--courses, --seeds and --perceptions need --batch");
  Config config = loadWalkConfig(args);
  if (!args.course.empty()) config.sim.course = args.course;
  if (args.seed >= 0) config.sim.seed = args.seed;
  config.validate();

  const sim::Course course = sim::loadCourse(config.sim.course, configDirectory() / "courses", config.sim.seed,
                                             config.sim.difficulty, config.robot);
  closedloop::SimWalkOptions options;
  options.config = config;
  options.perception = args.perception;
  if (!args.goal.empty()) options.goal = parseGoal(args.goal);
  if (!args.save_maps.empty()) {
    // The run folder is written in one piece at the end: a maps folder inside it would block that.
    const auto maps = std::filesystem::weakly_canonical(args.save_maps), out = std::filesystem::weakly_canonical(args.out);
    const auto rel = maps.lexically_relative(out);
    if (!rel.empty() && *rel.begin() != "..")
      fail(ErrorCategory::Input, "--save-maps '{}' must not be inside the output folder '{}'", args.save_maps, args.out);
    options.maps_dir = args.save_maps;
  }

  const double length_m = std::max(0.1, course.goal_x_m - course.start_xy.x());
  ProgressBar bar(fmt::format("walk {} ({})", course.name, args.perception), static_cast<std::size_t>(std::ceil(length_m * 100)));
  options.on_step = [&bar](int, double distance_m) { bar.set(static_cast<std::size_t>(distance_m * 100)); };
  log().info("walking '{}' with {} perception, seed {}", course.name, args.perception, config.sim.seed);

  const closedloop::SimWalkOutcome outcome = closedloop::runSimWalk(course, options);
  bar.finish();
  closedloop::writeRunFolder(args.out, outcome.record);

  const io::RunMetrics& m = outcome.record.metrics;
  std::cout << fmt::format("course {}: {} after {} steps ({})\n", m.course, m.completed ? "completed" : "NOT completed", m.steps,
                           outcome.walk.halt_reason);
  std::cout << fmt::format("  unsafe steps {}, stops {}, late plans {}, distance {:.2f} m in {:.1f} s ({:.2f} m/s), wall {:.1f} s\n",
                           m.unsafe_steps, m.stops, m.late_plans, m.distance_m, m.sim_time_s, m.mean_speed_mps, m.wall_time_s);
  std::cout << fmt::format("  liftoff -> plan latency p50 {:.1f} ms, p95 {:.1f} ms, max {:.1f} ms\n", m.latency_ms.p50_ms,
                           m.latency_ms.p95_ms, m.latency_ms.max_ms);
  if (m.map_error_m)
    std::cout << fmt::format("  map error in regions: mean {:+.1f} mm, std {:.1f} mm, p95 {:.1f} mm, coverage {:.0f}%\n",
                             1e3 * m.map_error_m->mean_m, 1e3 * m.map_error_m->std_m, 1e3 * m.map_error_m->p95_m,
                             100 * m.map_error_m->coverage);
  std::cout << fmt::format("  outputs: {}/ (metrics.json, report.html, figures/)\n", args.out);
  return 0;
}

}  // namespace

void registerWalkCommands(CLI::App& app, Context& context) {
  auto args = std::make_shared<WalkArgs>();
  args->sources.robot = "atlas";
  auto* walk = app.add_subcommand("walk", "walk a simulated course closed loop (the main job)");
  addConfigOptions(*walk, args->sources);
  walk->add_option("--course", args->course, "course preset (configs/courses/<name>.yaml) or YAML path [uneven-gaps]");
  walk->add_option("--seed", args->seed, "random seed (textures, noise, drift, random courses)")->check(CLI::NonNegativeNumber);
  walk->add_option("--perception", args->perception, "stereo | lidar | gt")->check(CLI::IsMember(closedloop::perceptionModes()))->default_str("stereo");
  walk->add_option("--out", args->out, "output folder")->default_str("out/walk");
  walk->add_option("--goal", args->goal, "navigation goal x,y,yaw (default: 1 m beyond the farthest region)")
      ->delimiter(',')
      ->expected(3);
  walk->add_flag("--realtime", args->realtime,
                 "perception and planning against the wall clock (applies configs/walk/realtime.yaml first)");
  walk->add_option("--save-maps", args->save_maps,
                   "new folder: every replanning's map window and its ground truth (replan_NNNN[.truth].heightmap.*)");
  walk->add_flag("--batch", args->batch, "run every course x seed x perception; --out gets summary.json/.md and a folder per run");
  walk->add_option("--courses", args->courses, "with --batch: comma-separated courses [sim.course]");
  walk->add_option("--seeds", args->seeds, "with --batch: seeds, e.g. 1-20 or 1,3,5 [sim.seed]");
  walk->add_option("--perceptions", args->perceptions, "with --batch: comma-separated perceptions [--perception]");
  walk->callback([&context, args] { context.action = [args] { return runWalk(*args); }; });
}

}  // namespace footfall::cli
