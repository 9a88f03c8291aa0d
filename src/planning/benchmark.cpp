#include "footfall/planning/benchmark.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include <time.h>

#include "footfall/core/error.hpp"
#include "footfall/planning/random_problems.hpp"

namespace footfall::planning {

namespace {

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(pos));
  const std::size_t j = std::min(i + 1, v.size() - 1);
  return v[i] + (pos - static_cast<double>(i)) * (v[j] - v[i]);
}

Json timing(const std::vector<double>& t) {
  return {{"p50_ms", percentile(t, 0.5)}, {"p95_ms", percentile(t, 0.95)},
          {"max_ms", t.empty() ? 0.0 : *std::max_element(t.begin(), t.end())}};
}

// CPU time of the calling thread: on a loaded machine wall-clock latencies include time spent
// waiting for a core, CPU time does not (every solver here runs on one thread).
double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

Json runPlannerBenchmark(const PlannerBenchmarkOptions& opt, const RobotConfig& robot, const PlanningConfig& config) {
  if (opt.problems < 1) fail(ErrorCategory::Input, "--problems must be >= 1");
  if (opt.footsteps_total < 3) fail(ErrorCategory::Input, "N (footsteps incl. the current two) must be >= 3");
  if (opt.footsteps_total_max != 0 && opt.footsteps_total_max < opt.footsteps_total)
    fail(ErrorCategory::Input, "the largest N ({}) must be >= N ({})", opt.footsteps_total_max, opt.footsteps_total);
  if (opt.min_regions < 2 || opt.max_regions < opt.min_regions) fail(ErrorCategory::Input, "need 2 <= min_regions <= max_regions");
  struct Run {
    std::vector<double> times, cpu;
    int solved = 0, optimal = 0;
    double max_diff_vs_bonmin = 0;
    int compared = 0;
    std::vector<double> ratio_vs_native;
  };
  std::map<std::string, Run> runs;
  std::vector<std::map<std::string, PlanResult>> results;
  Json per_problem = Json::array();
  for (int i = 0; i < opt.problems; ++i) {
    const std::uint64_t seed = opt.seed + static_cast<std::uint64_t>(i);
    const int regions = opt.min_regions + static_cast<int>(seed % static_cast<std::uint64_t>(opt.max_regions - opt.min_regions + 1));
    const int n_total = opt.footsteps_total_max > opt.footsteps_total
                            ? opt.footsteps_total + static_cast<int>(seed % static_cast<std::uint64_t>(opt.footsteps_total_max - opt.footsteps_total + 1))
                            : opt.footsteps_total;
    const FootstepProblem p = randomBlockProblem(seed, n_total - 2, regions, robot);
    std::map<std::string, PlanResult> per;
    for (const auto& solver : opt.solvers) {
      PlanOptions po;
      po.robot = robot;
      po.config = config;
      po.config.solver = solver;
      po.config.time_limit_s = opt.time_limit_s;
      po.config.astar_fallback = false;
      const double c0 = threadCpuMs();
      PlanResult r = planFootsteps(p, po);
      const double cpu_ms = threadCpuMs() - c0;
      Run& run = runs[solver];
      run.times.push_back(r.solve_time_ms);
      run.cpu.push_back(cpu_ms);
      if (r.hasPlan()) ++run.solved;
      if (r.status == PlanStatus::Optimal) ++run.optimal;
      per[solver] = std::move(r);
    }
    for (auto& [solver, r] : per) {
      auto b = per.find("bonmin");
      if (b != per.end() && solver != "bonmin" && r.status == PlanStatus::Optimal && b->second.status == PlanStatus::Optimal) {
        const double d = std::abs(r.objective - b->second.objective) / std::max(1.0, std::abs(b->second.objective));
        runs[solver].max_diff_vs_bonmin = std::max(runs[solver].max_diff_vs_bonmin, d);
        ++runs[solver].compared;
      }
      auto n = per.find("native");
      if (n != per.end() && r.hasPlan() && n->second.status == PlanStatus::Optimal)
        runs[solver].ratio_vs_native.push_back(r.objective / n->second.objective);
    }
    Json pj = {{"seed", seed}, {"regions", regions}, {"N", n_total}};
    for (const auto& [solver, r] : per)
      pj[solver] = {{"status", toString(r.status)}, {"objective", r.objective}, {"ms", r.solve_time_ms},
                    {"cpu_ms", runs[solver].cpu.back()}, {"nodes", r.nodes}};
    per_problem.push_back(std::move(pj));
    results.push_back(std::move(per));
  }
  Json out = {{"problems", opt.problems}, {"seed", opt.seed}, {"N", opt.footsteps_total},
              {"N_max", std::max(opt.footsteps_total, opt.footsteps_total_max)},
              {"regions", {opt.min_regions, opt.max_regions}}, {"rotation_segments", config.rotation_segments},
              {"time_limit_s", opt.time_limit_s}};
  Json solvers = Json::object();
  for (const auto& [name, run] : runs) {
    Json j = timing(run.times);
    j["cpu_p50_ms"] = percentile(run.cpu, 0.5);
    j["cpu_p95_ms"] = percentile(run.cpu, 0.95);
    j["solved"] = run.solved;
    j["optimal"] = run.optimal;
    if (runs.count("bonmin") && name != "bonmin") {
      j["max_rel_objective_diff_vs_bonmin"] = run.max_diff_vs_bonmin;
      j["compared_with_bonmin"] = run.compared;
    }
    if (!run.ratio_vs_native.empty()) {
      double s = 0;
      for (double r : run.ratio_vs_native) s += r;
      j["mean_objective_ratio_vs_native"] = s / static_cast<double>(run.ratio_vs_native.size());
    }
    solvers[name] = j;
  }
  // Time ratios vs native on the same problems (median of per-problem ratios).
  if (runs.count("native")) {
    for (auto& [name, run] : runs) {
      if (name == "native") continue;
      std::vector<double> ratios;
      for (std::size_t i = 0; i < run.times.size(); ++i)
        ratios.push_back(run.times[i] / std::max(1e-3, runs["native"].times[i]));
      solvers[name]["median_time_ratio_vs_native"] = percentile(ratios, 0.5);
    }
  }
  out["solvers"] = solvers;
  out["per_problem"] = per_problem;

  // Replanning while walking: execute the first step of each plan, replan from the new stance,
  // with and without the previous plan as warm start (the paper replans at every liftoff).
  if (opt.walk_replans > 0) {
    std::vector<double> warm_t, cold_t, warm_cpu, cold_cpu;
    int warm_opt = 0, agree = 0;
    PlanOptions po;
    po.robot = robot;
    po.config = config;
    po.config.solver = "native";
    po.config.time_limit_s = opt.time_limit_s;
    po.config.astar_fallback = false;
    // Walks over successive block fields until enough replans are collected (a walk ends where
    // the field does).
    for (int field = 0; static_cast<int>(warm_t.size()) < opt.walk_replans && field < 100; ++field) {
      FootstepProblem p = randomBlockProblem(opt.seed + 100000 + static_cast<std::uint64_t>(field), opt.footsteps_total - 2,
                                             opt.max_regions, robot);
      PlanResult prev = planFootsteps(p, po);
      while (static_cast<int>(warm_t.size()) < opt.walk_replans && prev.hasPlan() && !prev.plan.steps.empty()) {
        const Footstep taken = prev.plan.steps.front();
        (taken.side == Side::Left ? p.start_left : p.start_right) = taken;
        p.first_side = opposite(taken.side);
        PlanOptions warm = po;
        warm.warm_start = &prev.plan;
        const double c0 = threadCpuMs();
        PlanResult w = planFootsteps(p, warm);
        const double c1 = threadCpuMs();
        PlanResult c = planFootsteps(p, po);
        warm_cpu.push_back(c1 - c0);
        cold_cpu.push_back(threadCpuMs() - c1);
        warm_t.push_back(w.solve_time_ms);
        cold_t.push_back(c.solve_time_ms);
        if (w.status == PlanStatus::Optimal) ++warm_opt;
        if (w.hasPlan() && c.hasPlan() && std::abs(w.objective - c.objective) <= 1e-4 * std::max(1.0, std::abs(c.objective))) ++agree;
        // Stop where the plan no longer moves (the end of the field).
        if (w.hasPlan() && !w.plan.steps.empty()) {
          const Footstep& next = w.plan.steps.front();
          const Footstep& now = next.side == Side::Left ? p.start_left : p.start_right;
          if ((next.position - now.position).norm() < 1e-3) break;
        }
        prev = w;
      }
    }
    Json wj = timing(warm_t);
    wj["cpu_p50_ms"] = percentile(warm_cpu, 0.5);
    wj["cpu_p95_ms"] = percentile(warm_cpu, 0.95);
    wj["replans"] = static_cast<int>(warm_t.size());
    wj["optimal"] = warm_opt;
    wj["agree_with_cold"] = agree;
    wj["cold"] = timing(cold_t);
    wj["cold"]["cpu_p50_ms"] = percentile(cold_cpu, 0.5);
    wj["cold"]["cpu_p95_ms"] = percentile(cold_cpu, 0.95);
    out["warm_replan"] = wj;
  }
  return out;
}

}  // namespace footfall::planning
