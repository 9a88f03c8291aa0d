#include "footfall/autonomy/walking_loop.hpp"

#include <chrono>
#include <condition_variable>
#include <deque>
#include <future>
#include <mutex>
#include <thread>

#include "footfall/autonomy/navigation.hpp"
#include "footfall/core/error.hpp"
#include "footfall/core/log.hpp"
#include "footfall/core/thread_priority.hpp"

namespace footfall::autonomy {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Runs Perception::advanceTo on its own thread. In simulated-clock mode the loop sets a target
// time and may wait until it is reached; in realtime mode the target follows the wall clock.
class PerceptionWorker {
 public:
  PerceptionWorker(Perception& perception, bool realtime, int realtime_nice, Clock::time_point wall_start)
      : perception_(perception), realtime_(realtime), realtime_nice_(realtime_nice), wall_start_(wall_start), thread_([this] { run(); }) {}

  ~PerceptionWorker() { stop(); }

  void advanceTo(double t_s) {
    {
      std::lock_guard lock(mutex_);
      target_s_ = std::max(target_s_, t_s);
    }
    cv_.notify_all();
  }

  /// Blocks until every frame up to t_s has been consumed (simulated clock only).
  void waitUntil(double t_s) {
    advanceTo(t_s);
    std::unique_lock lock(mutex_);
    cv_.wait(lock, [&] { return reached_s_ >= t_s || error_ || stopping_; });
    rethrowIfFailed(lock);
  }

  void stop() {
    {
      std::lock_guard lock(mutex_);
      if (stopping_) return;
      stopping_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
  }

  void rethrowIfFailed() {
    std::unique_lock lock(mutex_);
    rethrowIfFailed(lock);
  }

 private:
  void rethrowIfFailed(std::unique_lock<std::mutex>&) {
    if (error_) {
      auto e = error_;
      error_ = nullptr;
      std::rethrow_exception(e);
    }
  }

  void run() {
    // On the wall clock the replanning has a deadline (touchdown) and perception does not: the
    // planner gets the contended cores first.
    if (realtime_ && realtime_nice_ > 0 && !lowerCurrentThreadPriority(realtime_nice_))
      log().debug("walking loop: could not lower the perception thread's priority");
    try {
      while (true) {
        double target = 0.0;
        {
          std::unique_lock lock(mutex_);
          if (realtime_) {
            cv_.wait_for(lock, std::chrono::milliseconds(5), [&] { return stopping_; });
            if (stopping_) return;
            target = std::chrono::duration<double>(Clock::now() - wall_start_).count();
          } else {
            cv_.wait(lock, [&] { return stopping_ || target_s_ > reached_s_; });
            if (stopping_) return;
            target = target_s_;
          }
        }
        perception_.advanceTo(target);
        {
          std::lock_guard lock(mutex_);
          reached_s_ = std::max(reached_s_, target);
        }
        cv_.notify_all();
      }
    } catch (...) {
      std::lock_guard lock(mutex_);
      error_ = std::current_exception();
      cv_.notify_all();
    }
  }

  Perception& perception_;
  bool realtime_;
  int realtime_nice_;
  Clock::time_point wall_start_;
  std::mutex mutex_;
  std::condition_variable cv_;
  double target_s_ = -1.0;
  double reached_s_ = -1.0;
  bool stopping_ = false;
  std::exception_ptr error_;
  std::thread thread_;  // last: starts after the members it uses exist
};

// One replanning: Algorithm 1's body after the stance prediction. Runs on the planning thread.
ReplanEvent replan(const LoopStages& stages, std::shared_ptr<const Heightmap> map, const Stance& predicted, Side first_swing,
                   const FootstepPlan* previous, const Eigen::Vector2d& course_line_origin, const WalkOptions& options,
                   Profiler& profiler, Clock::time_point start, const std::optional<Eigen::Vector3d>& vantage_goal) {
  ReplanEvent ev;
  ev.vantage = vantage_goal.has_value();
  ev.predicted_stance = predicted;
  ev.first_swing = first_swing;
  if (!map) {
    ev.validation.reason = "no terrain observed yet";
    ev.latency_ms = msSince(start);
    return ev;
  }
  const auto& cfg = options.autonomy;
  const Heightmap window = cropToWindow(*map, predicted, cfg.heading_rad, cfg.segment_behind_m, cfg.plan_reach_m, cfg.segment_half_width_m);
  {
    ScopedTimer t(profiler, "segment");
    ev.regions = std::make_shared<const RegionSet>(stages.segment(window));
    ev.stage_ms["segment"] = t.stop();
  }
  if (options.on_replan) ev.segment_input = std::make_shared<const Heightmap>(window);
  // An empty set is a perception gap, not the end of the course; nor is terrain seen ahead that
  // has no steppable region yet. Only when nothing lies ahead does the walk end.
  // Backing away from a dead end is not the end of the course, whatever lies ahead.
  const bool no_region_ahead = !vantage_goal && !ev.regions->regions.empty() &&
                               !regionsAhead(*ev.regions, predicted, cfg.heading_rad, cfg.region_ahead_margin_m);
  if (no_region_ahead && !options.user_goal &&
      knownTerrainAhead(window, predicted, cfg.heading_rad, cfg.region_ahead_margin_m + cfg.goal_beyond_farthest_region_m * 0.25)) {
    ev.waiting_for_terrain = true;
    ev.validation.reason = "terrain seen ahead has no steppable region yet";
    ev.latency_ms = msSince(start);
    return ev;
  }
  ev.end_of_course = no_region_ahead;
  if (vantage_goal) {
    ev.goal = vantage_goal;
  } else if (options.user_goal) {
    ev.goal = options.user_goal;
    if ((predicted.midpoint().head<2>() - options.user_goal->head<2>()).norm() < cfg.goal_tolerance_m) ev.end_of_course = true;
  } else {
    ev.goal = navigationGoal(*ev.regions, course_line_origin, cfg.heading_rad, cfg.goal_beyond_farthest_region_m);
  }
  if (ev.regions->regions.empty()) {
    ev.validation.reason = "no regions";
    ev.latency_ms = msSince(start);
    return ev;
  }
  if (ev.end_of_course || !ev.goal) {
    ev.validation.reason = "no region ahead";
    ev.end_of_course = true;
    ev.latency_ms = msSince(start);
    return ev;
  }
  PlanRequest request;
  request.stance = predicted;
  request.first_swing = first_swing;
  request.regions = std::make_shared<const RegionSet>(
      regionsWithinReach(*ev.regions, predicted, cfg.heading_rad, cfg.plan_reach_m, cfg.plan_yaw_window_rad));
  request.map = map;
  request.goal = *ev.goal;
  request.max_steps = cfg.plan_steps;
  request.min_steps = cfg.plan_min_steps;
  request.previous = previous;
  {
    ScopedTimer t(profiler, "plan");
    ev.outcome = stages.plan(request);
    if (!ev.outcome.ok && cfg.stance_footholds) {
      // Only as a fallback: a foothold repeats a placement, good or bad, so the regions decide
      // whenever they can.
      RegionSet with_footholds = *request.regions;
      addStanceFootholds(with_footholds, predicted);
      request.regions = std::make_shared<const RegionSet>(std::move(with_footholds));
      ev.outcome = stages.plan(request);
      ev.used_footholds = true;
    }
    ev.stage_ms["plan"] = t.stop();
  }
  if (!ev.outcome.ok) {
    ev.validation.reason = "planner: " + ev.outcome.status;
  } else if (ev.outcome.plan.steps.empty()) {
    ev.validation.reason = "planner returned no steps";
  } else if (ev.outcome.plan.steps.front().side != first_swing) {
    ev.validation.reason = "plan starts with the wrong foot";
  } else {
    ScopedTimer t(profiler, "validate");
    ev.validation = stages.validate(request, ev.outcome.plan);
    ev.stage_ms["validate"] = t.stop();
  }
  if (ev.validation.valid && stages.refine) {
    ScopedTimer t(profiler, "refine");
    ev.outcome.plan = stages.refine(request, ev.outcome.plan);
    ev.stage_ms["refine"] = t.stop();
  }
  ev.latency_ms = msSince(start);
  profiler.record("replan", ev.latency_ms);
  return ev;
}

}  // namespace

WalkResult runWalkingLoop(Robot& robot, Perception& perception, const LoopStages& stages, const WalkOptions& options) {
  options.autonomy.validate();
  options.gait.validate();
  if (!stages.segment || !stages.plan || !stages.validate)
    fail(ErrorCategory::Internal, "walking loop: segment, plan and validate stages must all be set");

  const auto& cfg = options.autonomy;
  const double support_s = options.gait.double_support_duration_s;
  const Clock::time_point wall_start = Clock::now();
  WalkResult result;
  PerceptionWorker worker(perception, cfg.realtime, cfg.realtime_perception_nice, wall_start);

  auto waitForPerception = [&](double t_s) {
    if (cfg.realtime) {
      std::this_thread::sleep_until(wall_start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(t_s)));
      worker.rethrowIfFailed();
    } else {
      worker.waitUntil(t_s);
    }
  };
  // Only the part of the map the replanning reads (cropped again, exactly, in replan()).
  auto takeSnapshot = [&](const Stance& stance) {
    ScopedTimer t(*result.profiler, "snapshot");
    return perception.snapshotWindow(
        planningWindow(stance, cfg.heading_rad, cfg.segment_behind_m, cfg.plan_reach_m, cfg.segment_half_width_m));
  };

  std::deque<Footstep> queue;
  FootstepPlan queued_plan;
  bool end_of_course = false;
  int failures_standing = 0;
  bool stopped = false;  // standing after having walked, waiting for a plan
  double waiting_since_s = -1.0;  // standing with no map or no region since then (< 0: not waiting)
  std::vector<std::future<ReplanEvent>> late_plans;  // finished (and discarded) before returning
  Side next_swing = options.first_swing;
  double t = 0.0;
  // The course line: along the heading through where the walk started (in the map frame).
  const Eigen::Vector2d course_line_origin = robot.stanceEstimate().midpoint().head<2>();

  // Progress of the stance: along the heading, or towards a user goal.
  const Eigen::Vector2d heading_dir(std::cos(cfg.heading_rad), std::sin(cfg.heading_rad));
  auto progressOf = [&](const Stance& stance) {
    const Eigen::Vector2d mid = stance.midpoint().head<2>();
    if (options.user_goal) return -(mid - options.user_goal->head<2>()).norm();
    return heading_dir.dot(mid);
  };
  double best_progress = progressOf(robot.stanceEstimate());
  int steps_without_progress = 0;
  // Backing away from a dead end: the goal behind the stance, the steps spent on it, and the
  // back-offs since the last progress.
  std::optional<Eigen::Vector3d> vantage_goal;
  int vantage_steps = 0, backoffs_here = 0;
  // The goal becomes a point behind the stance until the robot is there (or has tried for a
  // while); plans still stand only on regions.
  auto backAway = [&](const std::string& why) {
    const Eigen::Vector2d back = robot.stanceEstimate().midpoint().head<2>() - cfg.vantage_backoff_m * heading_dir;
    vantage_goal = Eigen::Vector3d(back.x(), back.y(), cfg.heading_rad);
    vantage_steps = 0;
    ++backoffs_here;
    ++result.vantage_backoffs;
    log().info("{}: backing away {:.2f} m to look at the ground ahead again", why, cfg.vantage_backoff_m);
  };

  auto accept = [&](ReplanEvent& ev) {
    if (ev.end_of_course) end_of_course = true;
    ev.accepted = !ev.late && ev.validation.valid && !ev.end_of_course;
    if (ev.accepted) {
      queued_plan = ev.outcome.plan;
      queue.assign(queued_plan.steps.begin(), queued_plan.steps.end());
    } else if (!ev.end_of_course) {
      ++result.rejected_plans;
    }
    if (ev.regions) result.final_regions = ev.regions;
  };
  auto record = [&](ReplanEvent&& ev) {
    if (options.on_replan) options.on_replan(ev);
    ev.segment_input.reset();
    result.replans.push_back(std::move(ev));
  };

  try {
    while (true) {
      if (static_cast<int>(result.steps.size()) >= cfg.max_steps) {
        result.halt_reason = fmt::format("step limit ({}) reached", cfg.max_steps);
        break;
      }
      if (t > cfg.max_sim_time_s) {
        result.halt_reason = fmt::format("time limit ({} s) reached", cfg.max_sim_time_s);
        break;
      }
      if (options.finished && options.finished()) {
        result.reached_end = true;
        result.halt_reason = "finish line crossed";
        break;
      }

      if (queue.empty()) {
        if (end_of_course) {
          result.reached_end = true;
          result.halt_reason = options.user_goal ? "goal reached" : "end of course: no region ahead";
          break;
        }
        // Both feet down and nothing queued: plan while standing. At the start this is the
        // first plan; later it is a stop (the robot waits for a plan).
        if (!result.steps.empty() && !stopped) {
          ++result.stops;
          stopped = true;
        }
        if (failures_standing >= cfg.max_consecutive_failed_plans && !vantage_goal && !result.steps.empty() &&
            cfg.vantage_after_steps > 0 && backoffs_here < cfg.max_vantage_backoffs) {
          // Nothing ahead is within reach from here, and the ground right past the toes is
          // below the camera's view or behind the legs: back away and look again before
          // giving up (the back-off gets its own tries).
          backAway(fmt::format("{} plans failed while standing", failures_standing));
          failures_standing = 0;
        }
        if (failures_standing >= cfg.max_consecutive_failed_plans) {
          result.halt_reason = fmt::format("stuck: {} consecutive plans failed while standing (last: {})", failures_standing,
                                           result.replans.empty() ? "" : result.replans.back().validation.reason);
          break;
        }
        waitForPerception(t);
        const Clock::time_point start = Clock::now();
        ReplanEvent ev = replan(stages, takeSnapshot(robot.stanceEstimate()), robot.stanceEstimate(), next_swing, nullptr, course_line_origin, options,
                                *result.profiler, start, vantage_goal);
        ev.time_s = t;
        ev.executed_steps = static_cast<int>(result.steps.size());
        ev.while_standing = true;
        accept(ev);
        // Waiting for the map to fill (no snapshot, or no region yet: fusion gates cells until
        // they have been seen in enough frames) is not a planning failure; it is bounded by
        // max_wait_for_map_s.
        const bool waiting_for_map = !ev.regions || ev.regions->regions.empty() || ev.waiting_for_terrain;
        if (ev.accepted || ev.end_of_course) {
          failures_standing = 0;
        } else if (!waiting_for_map) {
          ++failures_standing;
          // With both feet down either foot may move first: the other one may have a region
          // within reach where this one has none (a foot left behind on a higher top).
          next_swing = opposite(next_swing);
        }
        if (waiting_for_map) {
          if (waiting_since_s < 0) waiting_since_s = std::max(t, perception.warmupTime());
          if (t - waiting_since_s > cfg.max_wait_for_map_s) {
            result.halt_reason = fmt::format("no steppable terrain seen after waiting {:.1f} s", t - waiting_since_s);
            record(std::move(ev));
            break;
          }
        } else {
          waiting_since_s = -1.0;
        }
        record(std::move(ev));
        if (queue.empty() && !end_of_course) t += support_s;  // wait, let perception see more
        continue;
      }

      // Liftoff of the next queued step.
      const Footstep step = queue.front();
      queue.pop_front();
      t = robot.beginStep(step, t);
      const Stance predicted = predictStance(robot.stanceEstimate(), step);
      waitForPerception(t);
      const Clock::time_point liftoff_wall = Clock::now();
      auto snapshot = takeSnapshot(predicted);
      const FootstepPlan previous = queued_plan;
      auto pending = std::async(std::launch::async, [&, snapshot, predicted, previous, side = opposite(step.side), goal = vantage_goal] {
        return replan(stages, snapshot, predicted, side, &previous, course_line_origin, options, *result.profiler, liftoff_wall, goal);
      });
      const double t_land = robot.touchdownTime();
      // Perception keeps running while planning (on the simulated clock only if asked: there it
      // would be the simulator's renderer, unthrottled, that the replanning competes with).
      const bool overlap = cfg.realtime || cfg.perception_while_planning;
      if (overlap) worker.advanceTo(t_land);

      ReplanEvent ev;
      if (cfg.realtime) {
        const auto deadline = wall_start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(t_land));
        if (pending.wait_until(deadline) != std::future_status::ready) {
          // Not ready at touchdown: keep walking on the queue; the plan is dropped.
          ev.predicted_stance = predicted;
          ev.first_swing = opposite(step.side);
          ev.late = true;
          ev.validation.reason = "late: not ready at touchdown";
          ev.latency_ms = msSince(liftoff_wall);
          ++result.late_plans;
          late_plans.push_back(std::move(pending));
        } else {
          ev = pending.get();
        }
      } else {
        ev = pending.get();
        waitForPerception(t_land);  // advances perception to touchdown if it was not running
      }
      ev.time_s = t;
      ev.executed_steps = static_cast<int>(result.steps.size());
      result.latency_ms.push_back(ev.latency_ms);

      StepOutcome outcome = robot.completeStep();
      if (!outcome.safe) ++result.unsafe_steps;
      result.steps.push_back(outcome);
      if (options.on_step) options.on_step(outcome, static_cast<int>(result.steps.size()));
      next_swing = opposite(step.side);
      accept(ev);
      record(std::move(ev));
      failures_standing = 0;
      stopped = false;
      t = outcome.touchdown_time_s;
      if (outcome.fell) {
        result.fell = true;
        result.halt_reason = "fell: " + outcome.note;
        break;
      }
      const double progress = progressOf(robot.stanceEstimate());
      if (progress > best_progress + cfg.min_progress_m) {
        best_progress = progress;
        steps_without_progress = 0;
        backoffs_here = 0;
        vantage_goal.reset();
      } else {
        // One allowance of steps per dead end, back-offs included: marking time lets the state
        // estimate drift under the feet.
        ++steps_without_progress;
        if (vantage_goal) {
          // Backed far enough (or long enough): walk on from the new view point.
          const bool there = (robot.stanceEstimate().midpoint().head<2>() - vantage_goal->head<2>()).norm() < cfg.goal_tolerance_m;
          if (there || ++vantage_steps >= 2 * cfg.vantage_after_steps) vantage_goal.reset();
        } else if (cfg.vantage_after_steps > 0 && backoffs_here < cfg.max_vantage_backoffs &&
                   steps_without_progress >= cfg.vantage_after_steps * (backoffs_here + 1)) {
          backAway(fmt::format("no progress in {} steps", steps_without_progress));
        }
        if (cfg.max_steps_without_progress > 0 && steps_without_progress >= cfg.max_steps_without_progress) {
          result.halt_reason = fmt::format("stuck: {} steps without {:.2f} m of progress (stepping in place at a dead end)",
                                           steps_without_progress, cfg.min_progress_m);
          break;
        }
      }
    }
    for (auto& f : late_plans) f.wait();
    waitForPerception(t);
    result.final_map = perception.snapshot();
  } catch (...) {
    for (auto& f : late_plans) f.wait();
    worker.stop();
    throw;
  }
  worker.stop();
  result.sim_time_s = t;
  result.wall_time_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  return result;
}

}  // namespace footfall::autonomy
