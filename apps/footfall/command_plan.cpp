// footfall plan: regions.json + current feet + goal -> plan.json (MIQP footstep planner).
// footfall bench planner: native branch-and-bound vs Bonmin, CBC and the lattice planner.

#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include <fmt/format.h>

#include "cli.hpp"
#include "footfall/core/error.hpp"
#include "footfall/core/json.hpp"
#include "footfall/io/plan_json.hpp"
#include "footfall/io/regions_json.hpp"
#include "footfall/planning/benchmark.hpp"
#include "footfall/planning/planner.hpp"

namespace footfall::cli {
namespace {

namespace fs = std::filesystem;

std::vector<double> parseNumbers(const std::string& text, std::size_t count, const char* option) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      const double x = std::stod(item, &used);
      if (used != item.size()) throw std::invalid_argument(item);
      v.push_back(x);
    } catch (const std::exception&) {
      fail(ErrorCategory::Input, "{}: '{}' is not a number", option, item);
    }
  }
  if (v.size() != count) fail(ErrorCategory::Input, "{} needs {} comma-separated numbers, got '{}'", option, count, text);
  for (double x : v)
    if (!std::isfinite(x)) fail(ErrorCategory::Input, "{}: values must be finite, got '{}'", option, text);
  return v;
}

Footstep footFrom(const std::string& text, Side side, const char* option) {
  const auto v = parseNumbers(text, 4, option);
  Footstep f;
  f.side = side;
  f.position = Eigen::Vector3d(v[0], v[1], v[2]);
  f.yaw_rad = v[3];
  return f;
}

Json solverJson(const planning::PlanResult& r) {
  auto num = [](double x) { return std::isfinite(x) ? Json(x) : Json(nullptr); };
  return {{"name", r.solver}, {"status", planning::toString(r.status)}, {"objective", num(r.objective)},
          {"lower_bound", num(r.lower_bound)}, {"gap", num(r.gap)}, {"nodes", r.nodes}, {"solve_time_ms", r.solve_time_ms},
          {"reason", r.reason}, {"warnings", r.warnings}};
}

struct PlanArgs {
  ConfigSources sources;
  fs::path regions, out, warm_start;
  std::string start_left, start_right, goal, first, solver;
  int max_steps = 0;
  int min_steps = 1;
  double time_limit_ms = 0;
};

int runPlan(const PlanArgs& a) {
  Config cfg = loadConfig(a.sources);
  if (!a.solver.empty()) applyConfigOverride("planning.solver=" + a.solver, cfg);
  if (a.time_limit_ms > 0) cfg.planning.time_limit_s = a.time_limit_ms / 1000.0;
  cfg.validate();
  std::error_code ec;
  if (fs::exists(a.out, ec) && fs::equivalent(a.out, a.regions, ec))
    fail(ErrorCategory::Input, "--out '{}' is the regions file; refusing to overwrite it", a.out.string());
  planning::FootstepProblem problem;
  problem.regions = io::readRegions(a.regions);
  problem.start_left = footFrom(a.start_left, Side::Left, "--start-left");
  problem.start_right = footFrom(a.start_right, Side::Right, "--start-right");
  const auto g = parseNumbers(a.goal, 3, "--goal");
  problem.goal_xy_yaw = Eigen::Vector3d(g[0], g[1], g[2]);
  problem.max_steps = a.max_steps > 0 ? a.max_steps : std::min(8, cfg.robot.step.max_steps_per_plan);
  problem.min_steps = a.min_steps;
  if (!a.first.empty()) problem.first_side = sideFromString(a.first);
  planning::PlanOptions options;
  options.robot = cfg.robot;
  options.config = cfg.planning;
  FootstepPlan previous;
  if (!a.warm_start.empty()) {
    previous = io::readPlan(a.warm_start);
    options.warm_start = &previous;
  }
  const planning::PlanResult r = planning::planFootsteps(problem, options);
  for (const auto& w : r.warnings) std::cerr << "footfall: warning: " << w << "\n";
  if (!r.hasPlan()) {
    std::cerr << "footfall: no plan (" << planning::toString(r.status) << "): " << r.reason << "\n";
    return 1;
  }
  const auto check = planning::validatePlan(problem, r.plan.steps, cfg.robot);
  if (!check.valid) fail(ErrorCategory::Internal, "the planner returned an invalid plan: {}", check.reasons.front());
  io::writePlan(a.out, r.plan, solverJson(r));
  std::cout << fmt::format("{} plan: {} steps, objective {:.6g}, gap {:.2e}, {} nodes, {:.1f} ms ({}) -> {}\n",
                           planning::toString(r.status), r.plan.steps.size(), r.objective, r.gap, r.nodes, r.solve_time_ms,
                           r.solver, a.out.string());
  for (const auto& s : r.plan.steps)
    std::cout << fmt::format("  {:5s} x {:7.3f} y {:7.3f} z {:6.3f} yaw {:6.3f} region {}\n", toString(s.side), s.position.x(),
                             s.position.y(), s.position.z(), s.yaw_rad, s.region_id);
  return 0;
}

}  // namespace

void registerPlanCommands(CLI::App& app, Context& context) {
  auto args = std::make_shared<PlanArgs>();
  args->sources.robot = "atlas";
  auto* plan = app.add_subcommand("plan", "plan footsteps over safe regions (mixed-integer convex, certified optimal)");
  addConfigOptions(*plan, args->sources);
  plan->add_option("--regions", args->regions, "regions.json")->required()->check(CLI::ExistingFile);
  plan->add_option("--start-left", args->start_left, "current left foot x,y,z,yaw")->required();
  plan->add_option("--start-right", args->start_right, "current right foot x,y,z,yaw")->required();
  plan->add_option("--goal", args->goal, "goal x,y,yaw of the stance midpoint")->required();
  plan->add_option("--max-steps", args->max_steps, "footsteps to plan at most (default min(8, robot.step.max_steps_per_plan))");
  plan->add_option("--min-steps", args->min_steps, "footsteps to plan at least (default 1)");
  plan->add_option("--solver", args->solver, "native|bonmin|cbc|astar (default planning.solver)")
      ->check(CLI::IsMember({"native", "bonmin", "cbc", "astar"}));
  plan->add_option("--time-limit-ms", args->time_limit_ms, "solver time limit (default planning.time_limit_s)");
  plan->add_option("--first", args->first, "foot that moves first: left|right (default: the goal's side)")
      ->check(CLI::IsMember({"left", "right"}));
  plan->add_option("--warm-start", args->warm_start, "previous plan.json to seed the search")->check(CLI::ExistingFile);
  plan->add_option("--out", args->out, "output plan.json")->required();
  plan->callback([&context, args] { context.action = [args] { return runPlan(*args); }; });

  auto& bench = commandGroup(app, "bench", "benchmarks");
  auto bargs = std::make_shared<planning::PlannerBenchmarkOptions>();
  auto sources = std::make_shared<ConfigSources>();
  sources->robot = "atlas";
  auto json_out = std::make_shared<fs::path>();
  auto solvers = std::make_shared<std::string>("native,bonmin,cbc,astar");
  auto* cmd = bench.add_subcommand("planner", "native branch-and-bound vs Bonmin, CBC and lattice A* on random block fields");
  addConfigOptions(*cmd, *sources);
  cmd->add_option("--problems", bargs->problems, "number of random problems")->default_val(50);
  cmd->add_option("--seed", bargs->seed, "first seed")->default_val(1);
  cmd->add_option("--footsteps", bargs->footsteps_total, "N: planned steps + the two current feet")->default_val(8);
  cmd->add_option("--footsteps-max", bargs->footsteps_total_max, "vary N over --footsteps..this by seed (default: fixed N)");
  cmd->add_option("--max-regions", bargs->max_regions, "regions per problem: 3..this")->default_val(20);
  cmd->add_option("--solvers", *solvers, "comma-separated subset of native,bonmin,cbc,astar");
  cmd->add_option("--time-limit-ms", bargs->time_limit_s, "per solve (ms)")->default_val(10000);
  cmd->add_option("--replans", bargs->walk_replans, "warm-started replans on a walking sequence")->default_val(20);
  cmd->add_option("--json", *json_out, "write the results as JSON");
  cmd->callback([&context, bargs, sources, json_out, solvers] {
    context.action = [bargs, sources, json_out, solvers] {
      Config cfg = loadConfig(*sources);
      planning::PlannerBenchmarkOptions o = *bargs;
      o.time_limit_s = bargs->time_limit_s / 1000.0;
      o.solvers.clear();
      std::stringstream ss(*solvers);
      std::string s;
      while (std::getline(ss, s, ','))
        if (!s.empty()) {
          if (s != "native" && s != "bonmin" && s != "cbc" && s != "astar") fail(ErrorCategory::Input, "--solvers: unknown solver '{}'", s);
          o.solvers.push_back(s);
        }
      const Json result = planning::runPlannerBenchmark(o, cfg.robot, cfg.planning);
      if (!json_out->empty()) writeJsonFile(*json_out, result);
      std::cout << result.dump(2) << "\n";
      return 0;
    };
  });
}

}  // namespace footfall::cli
