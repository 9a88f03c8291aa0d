#include "footfall/closedloop/walk.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>

#include "footfall/autonomy/navigation.hpp"
#include "footfall/closedloop/lidar_perception.hpp"
#include "footfall/closedloop/perception.hpp"
#include "footfall/closedloop/sim_robot.hpp"
#include "footfall/core/error.hpp"
#include "footfall/core/log.hpp"
#include "footfall/core/pose.hpp"
#include "footfall/eval/map_error.hpp"
#include "footfall/io/heightmap_io.hpp"
#include "footfall/planning/planner.hpp"
#include "footfall/report/report_html.hpp"
#include "footfall/sim/world.hpp"
#include "footfall/terrain/foothold.hpp"
#include "footfall/terrain/segmentation.hpp"

namespace footfall::closedloop {
namespace {

planning::FootstepProblem problemOf(const autonomy::PlanRequest& request) {
  planning::FootstepProblem p;
  if (request.regions) p.regions = *request.regions;
  p.start_left = request.stance.left;
  p.start_right = request.stance.right;
  p.goal_xy_yaw = request.goal;
  p.max_steps = request.max_steps;
  p.min_steps = request.min_steps;
  p.first_side = request.first_swing;
  return p;
}

io::LatencySummary summarize(const std::vector<double>& samples_ms) {
  const StageStats s = computeStats(samples_ms);
  return {s.count ? s.p50_ms : 0.0, s.count ? s.p95_ms : 0.0, s.max_ms};
}

io::MapErrorSummary toSummary(const eval::HeightErrorStats& s) {
  io::MapErrorSummary m;
  m.mean_m = s.mean_m;
  m.std_m = s.std_m;
  m.p95_m = s.p95_abs_m;
  m.coverage = s.coverage;
  m.cells = s.cells;
  return m;
}

io::TrajectorySample sample(double t, const Eigen::Isometry3d& T) {
  io::TrajectorySample s;
  s.time_s = t;
  s.T_world_body = T;
  return s;
}

}  // namespace

autonomy::LoopStages makeLoopStages(const Config& config) {
  autonomy::LoopStages stages;
  stages.segment = [config](const Heightmap& map) {
    return terrain::segmentTerrain(map, config.terrain, config.robot.foot).regions;
  };
  stages.plan = [config](const autonomy::PlanRequest& request) {
    planning::PlanOptions options;
    options.robot = config.robot;
    options.config = config.planning;
    options.config.search.max_nodes = std::min(config.planning.search.max_nodes, config.autonomy.plan_max_nodes);
    options.warm_start = request.previous;
    const planning::PlanResult r = planning::planFootsteps(problemOf(request), options);
    autonomy::PlanOutcome out;
    out.ok = r.hasPlan();
    out.plan = r.plan;
    out.status = planning::toString(r.status);
    if (!r.reason.empty()) out.status += ": " + r.reason;
    out.solver_stats = {{"solver", r.solver}, {"status", planning::toString(r.status)}, {"nodes", r.nodes},
                        {"gap", r.gap},       {"solve_time_ms", r.solve_time_ms},
                        {"regions", request.regions ? request.regions->regions.size() : 0}};
    return out;
  };
  stages.validate = [config](const autonomy::PlanRequest& request, const FootstepPlan& plan) {
    const planning::PlanValidation v =
        planning::validatePlan(problemOf(request), plan.steps, config.robot, request.map.get());
    autonomy::ValidationOutcome out;
    out.valid = v.valid;
    if (!v.valid && !v.reasons.empty()) out.reason = v.reasons.front();
    return out;
  };
  if (config.terrain.foothold.enabled || config.autonomy.stance_contact_margin_m > 0) {
    stages.refine = [config](const autonomy::PlanRequest& request, const FootstepPlan& plan) {
      FootstepPlan out = plan;
      if (config.terrain.foothold.enabled && request.map)
        for (auto& s : out.steps) s = terrain::refineFoothold(*request.map, s, config.robot.foot, config.terrain.foothold);
      // The first step moves a foot that has landed (the other one may still be in swing): put
      // back on its own spot, it takes the plane it stands on.
      if (!out.steps.empty())
        out.steps.front() = autonomy::onStanceContact(out.steps.front(), request.stance.foot(out.steps.front().side), config.robot.foot,
                                                      config.autonomy.stance_contact_margin_m);
      return out;
    };
  }
  return stages;
}

void requirePerceptionMode(const std::string& mode) {
  for (const auto& m : perceptionModes())
    if (m == mode) return;
  std::string names;
  for (const auto& m : perceptionModes()) names += (names.empty() ? "" : ", ") + m;
  fail(ErrorCategory::Input, "unknown perception '{}' (available: {})", mode, names);
}

SimWalkOutcome runSimWalk(const sim::Course& course, const SimWalkOptions& options) {
  const Config& cfg = options.config;
  requirePerceptionMode(options.perception);
  sim::World world(course);
  SimRobot robot(cfg.robot, cfg.sim, world, course.start_xy, course.start_yaw_rad);
  Profiler perception_profiler;
  std::unique_ptr<autonomy::Perception> perception;
  if (options.perception == "stereo") perception = std::make_unique<StereoPerception>(world, robot, cfg, perception_profiler);
  else if (options.perception == "lidar") perception = std::make_unique<LidarPerception>(world, robot, cfg, perception_profiler);
  else perception = std::make_unique<GroundTruthPerception>(world, robot, cfg, perception_profiler);

  autonomy::WalkOptions walk_options;
  walk_options.autonomy = cfg.autonomy;
  walk_options.autonomy.heading_rad = course.start_yaw_rad;
  walk_options.gait = cfg.robot.gait;
  walk_options.user_goal = options.goal;
  if (!options.goal) {
    // The course ends at its goal line (its floor goes on beyond it, as far as the camera sees).
    walk_options.finished = [&] {
      return robot.humanoid().foot(Side::Left).position.x() > course.goal_x_m &&
             robot.humanoid().foot(Side::Right).position.x() > course.goal_x_m;
    };
  }
  const Eigen::Vector2d start_mid = robot.stanceEstimate().midpoint().head<2>();
  if (options.on_step) {
    walk_options.on_step = [&](const autonomy::StepOutcome& step, int n) {
      options.on_step(n, std::max(0.0, (step.landed.position.head<2>() - start_mid).dot(
                                             Eigen::Vector2d(std::cos(course.start_yaw_rad), std::sin(course.start_yaw_rad)))));
    };
  }

  const GridGeometry course_grid = GridGeometry::covering(course.extent[0], course.extent[1], course.extent[2], course.extent[3],
                                                          cfg.fusion.heightmap_resolution_m);
  std::optional<Heightmap> truth_world;
  auto truthWorld = [&]() -> const Heightmap& {
    if (!truth_world) truth_world = sim::groundTruthHeightmap(world.staticScene(), course_grid, cfg.sim.threads);
    return *truth_world;
  };
  if (!options.maps_dir.empty()) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (fs::exists(options.maps_dir, ec) && !(fs::is_directory(options.maps_dir, ec) && fs::is_empty(options.maps_dir, ec)))
      fail(ErrorCategory::Io, "maps folder '{}' exists and is not empty", options.maps_dir.string());
    fs::create_directories(options.maps_dir, ec);
    if (ec) fail(ErrorCategory::Io, "cannot create maps folder '{}': {}", options.maps_dir.string(), ec.message());
    walk_options.on_replan = [&, n = 0](const autonomy::ReplanEvent& ev) mutable {
      const int index = n++;
      if (!ev.segment_input) return;
      const CameraSample cam = robot.cameraAt(ev.time_s);
      const Eigen::Isometry3d T_HW_world = cam.T_estimate_camera * cam.T_world_camera.inverse();
      const std::string stem = fmt::format("replan_{:04d}", index);
      io::writeHeightmap(options.maps_dir / (stem + ".heightmap.yaml"), *ev.segment_input);
      io::writeHeightmap(options.maps_dir / (stem + ".truth.heightmap.yaml"),
                         transformHeightmap(truthWorld(), T_HW_world, ev.segment_input->geometry));
    };
  }

  SimWalkOutcome out;
  out.walk = autonomy::runWalkingLoop(robot, *perception, makeLoopStages(cfg), walk_options);
  const autonomy::WalkResult& w = out.walk;

  // --- the record ---------------------------------------------------------------------------
  io::RunRecord& rec = out.record;
  io::RunMetrics& m = rec.metrics;
  m.course = course.name;
  m.perception = options.perception;
  m.seed = cfg.sim.seed;
  const Footstep& left = robot.humanoid().foot(Side::Left);
  const Footstep& right = robot.humanoid().foot(Side::Right);
  m.completed = !w.fell && left.position.x() > course.goal_x_m && right.position.x() > course.goal_x_m;
  m.steps = static_cast<int>(w.steps.size());
  m.unsafe_steps = w.unsafe_steps;
  m.stops = w.stops;
  m.late_plans = w.late_plans;
  const Eigen::Vector2d end_mid = 0.5 * (left.position + right.position).head<2>();
  const Eigen::Vector2d start_true = course.start_xy;
  m.distance_m = (end_mid - start_true).norm();
  m.sim_time_s = w.sim_time_s;
  m.wall_time_s = w.wall_time_s;
  m.mean_speed_mps = w.sim_time_s > 0 ? m.distance_m / w.sim_time_s : 0.0;
  m.latency_ms = summarize(w.latency_ms);
  for (const Profiler* p : {w.profiler.get(), &perception_profiler})
    for (const auto& stage : p->stages()) m.stage_ms[stage] = summarize(p->samples(stage));
  m.state_drift_m = robot.driftMetres();
  m.camera_fov_x_deg = cfg.sim.camera.hfov_deg;
  m.camera_fov_y_deg = cfg.sim.camera.vfov_deg;
  m.extra["halt_reason"] = w.halt_reason;
  m.extra["fell"] = w.fell;
  m.extra["rejected_plans"] = w.rejected_plans;
  m.extra["vantage_backoffs"] = w.vantage_backoffs;
  if (auto* gt = dynamic_cast<GroundTruthPerception*>(perception.get())) m.extra["perception_dropped_frames"] = gt->droppedFrames();
  if (auto* stereo = dynamic_cast<StereoPerception*>(perception.get())) {
    m.extra["valid_depth_fraction"] = stereo->validDepthFraction();
    m.extra["perception_dropped_frames"] = stereo->droppedFrames();
    m.extra["tracked_frames"] = stereo->trackedFrames();
    m.extra["tracking_fallback_frames"] = stereo->fallbackFrames();
    m.extra["tracking_fallback_gates"] = stereo->fallbackGates();
  }

  // Replannings and the steps they produced.
  int last_accepted = -1;
  std::size_t next_replan = 0;
  for (std::size_t i = 0; i < w.steps.size(); ++i) {
    while (next_replan < w.replans.size() &&
           (w.replans[next_replan].executed_steps < static_cast<int>(i) ||
            (w.replans[next_replan].executed_steps == static_cast<int>(i) && w.replans[next_replan].while_standing))) {
      if (w.replans[next_replan].accepted) last_accepted = static_cast<int>(next_replan);
      ++next_replan;
    }
    const autonomy::StepOutcome& s = w.steps[i];
    io::ExecutedStep e;
    e.index = static_cast<int>(i);
    e.time_s = s.touchdown_time_s;
    e.step = s.landed;
    e.commanded = s.target;
    e.plan_index = last_accepted;
    e.safety.supported_fraction = s.supported_fraction;
    e.safety.height_error_m = s.height_error_m;
    e.safety.normal_error_deg = s.normal_error_deg;
    e.safety.safe = s.safe;
    rec.steps.push_back(e);
  }
  for (std::size_t i = 0; i < w.replans.size(); ++i) {
    const autonomy::ReplanEvent& ev = w.replans[i];
    io::ReplanRecord r;
    r.index = static_cast<int>(i);
    r.time_s = ev.time_s;
    r.swing_side = opposite(ev.first_swing);
    r.predicted_stance = {ev.predicted_stance.left, ev.predicted_stance.right};
    r.goal = ev.goal;
    if (ev.regions) r.regions = *ev.regions;
    r.plan = ev.outcome.plan;
    r.solver.solver = ev.outcome.solver_stats.value("solver", "");
    r.solver.status = ev.outcome.status.empty() ? ev.validation.reason : ev.outcome.status;
    r.solver.nodes = ev.outcome.solver_stats.value("nodes", 0);
    r.solver.gap = ev.outcome.solver_stats.value("gap", 0.0);
    r.latency_ms = ev.latency_ms;
    r.stage_ms = ev.stage_ms;
    r.accepted = ev.accepted;
    r.late = ev.late;
    r.vantage = ev.vantage;
    r.used_footholds = ev.used_footholds;
    r.T_world_camera = robot.cameraAt(ev.time_s).T_estimate_camera;
    rec.replans.push_back(std::move(r));
  }

  // Maps: the final perception map (H:W) and the ground truth moved into the same frame.
  const CameraSample last = robot.cameraAt(w.sim_time_s);
  const Eigen::Isometry3d T_HW_world = last.T_estimate_camera * last.T_world_camera.inverse();
  if (w.final_map) rec.heightmap = *w.final_map;
  else rec.heightmap = Heightmap::allocate(course_grid);
  rec.ground_truth = transformHeightmap(truthWorld(), T_HW_world, rec.heightmap.geometry);
  if (w.final_regions) rec.regions = *w.final_regions;
  // The LIDAR map of the same walk beside every run (the paper's reference, Fig. 4-5): the
  // laser's lines over the whole walk, registered through the same state estimate.
  {
    Profiler lidar_profiler;
    LidarPerception lidar_walk(world, robot, cfg, lidar_profiler);
    auto* lidar = dynamic_cast<LidarPerception*>(perception.get());
    if (!lidar) {
      lidar_walk.advanceTo(w.sim_time_s);
      lidar = &lidar_walk;
    }
    rec.lidar = transformHeightmap(lidar->accumulated(), Eigen::Isometry3d::Identity(), rec.heightmap.geometry);
    m.extra["lidar_points"] = lidar->pointCount();
  }
  const eval::GridMask mask = eval::mapErrorMask(rec.heightmap.geometry, rec.regions);
  m.map_error_m = toSummary(eval::heightErrorStats(rec.heightmap, *rec.ground_truth, &mask));
  m.lidar_map_error_m = toSummary(eval::heightErrorStats(*rec.lidar, *rec.ground_truth, &mask));

  for (const auto& p : robot.trajectory()) rec.trajectory.push_back(sample(p.time_s, p.T_world_pelvis));
  const double rate = cfg.sim.camera.rate_hz;
  for (int k = 0; k / rate <= w.sim_time_s; ++k) rec.camera_trajectory.push_back(sample(k / rate, robot.cameraAt(k / rate).T_world_camera));
  return out;
}

void writeRunFolder(const std::filesystem::path& dir, const io::RunRecord& record) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) fail(ErrorCategory::Io, "output '{}' exists and is not a folder", dir.string());
    const bool empty = fs::is_empty(dir, ec);
    if (!empty && !fs::exists(dir / io::kMetricsFile, ec))
      fail(ErrorCategory::Io, "refusing to replace '{}': it is not empty and not an earlier run folder (no {})", dir.string(),
           io::kMetricsFile);
  }
  const fs::path parent = dir.has_parent_path() ? dir.parent_path() : fs::path(".");
  fs::create_directories(parent, ec);
  if (ec) fail(ErrorCategory::Io, "cannot create output folder '{}': {}", parent.string(), ec.message());
  const fs::path staging = parent / (dir.filename().string() + ".partial-" + std::to_string(::getpid()));
  fs::remove_all(staging, ec);
  try {
    io::writeRunRecord(staging, record);
    report::writeReport(record, staging);
  } catch (...) {
    fs::remove_all(staging, ec);
    throw;
  }
  fs::remove_all(dir, ec);
  fs::rename(staging, dir, ec);
  if (ec) {
    fs::remove_all(staging, ec);
    fail(ErrorCategory::Io, "cannot move the run into place at '{}'", dir.string());
  }
}

}  // namespace footfall::closedloop
