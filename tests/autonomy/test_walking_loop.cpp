// The walking loop against a small fake world: a row of flat platforms, a robot that lands
// exactly where told, a perception that "sees" the platforms once frames have arrived, and a
// simple forward-stepping planner. The point is the loop's behaviour (Algorithm 1), not the
// quality of these stand-ins.

#include <atomic>
#include <cmath>
#include <thread>

#include <gtest/gtest.h>

#include "common/config_errors.hpp"
#include "footfall/autonomy/navigation.hpp"
#include "footfall/autonomy/walking_loop.hpp"
#include "footfall/core/angles.hpp"
#include "footfall/core/error.hpp"

using namespace footfall;
using namespace footfall::autonomy;

namespace {

SafeRegion boxRegion(int id, double x0, double x1, double y0, double y1, double z) {
  SafeRegion r;
  r.id = id;
  r.plane = Plane::fromSlope(0, 0, z);
  r.polygon = ConvexPolygon2::fromVertices({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}});
  r.A.resize(6, 3);
  r.A << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1;
  r.b.resize(6);
  r.b << x1, -x0, y1, -y0, 0.4, 0.4;
  r.yaw_min_rad = -0.4;
  r.yaw_max_rad = 0.4;
  r.area_m2 = r.polygon.area();
  return r;
}

// A 3 m walkway ending at x = 3.
RegionSet walkway() {
  RegionSet set;
  set.regions.push_back(boxRegion(0, -0.5, 3.0, -0.4, 0.4, 0.0));
  return set;
}

Footstep foot(Side side, double x, double y) {
  Footstep f;
  f.side = side;
  f.position = {x, y, 0.0};
  return f;
}

class ExactRobot : public Robot {
 public:
  explicit ExactRobot(double swing_s = 0.5, double support_s = 0.2) : swing_s_(swing_s), support_s_(support_s) {
    stance_.left = foot(Side::Left, 0, 0.13);
    stance_.right = foot(Side::Right, 0, -0.13);
  }
  Stance stanceEstimate() const override { return stance_; }
  double beginStep(const Footstep& target, double t_s) override {
    EXPECT_FALSE(in_swing_) << "two feet in the air";
    in_swing_ = true;
    target_ = target;
    const double liftoff = t_s + support_s_;  // double support (weight shift) before liftoff
    liftoffs.push_back(liftoff);
    touchdown_ = liftoff + swing_s_;
    return liftoff;
  }
  double touchdownTime() const override { return touchdown_; }
  StepOutcome completeStep() override {
    in_swing_ = false;
    stance_.foot(target_.side) = target_;
    StepOutcome o;
    o.target = o.landed = target_;
    o.safe = std::abs(target_.position.y()) < 0.4 && target_.position.x() < 3.0;
    o.touchdown_time_s = touchdown_;
    return o;
  }
  std::vector<double> liftoffs;


 private:
  Stance stance_;
  Footstep target_;
  bool in_swing_ = false;
  double touchdown_ = 0.0;
  double swing_s_, support_s_;
};

// Sees the walkway once the first frame (t = 0.1 s) has been consumed.
class FakePerception : public Perception {
 public:
  explicit FakePerception(double first_frame_s = 0.1, bool throw_at_2s = false)
      : first_frame_s_(first_frame_s), throw_at_2s_(throw_at_2s) {}
  void advanceTo(double t_s) override {
    if (throw_at_2s_ && t_s > 2.0) fail(ErrorCategory::Numeric, "fusion diverged");
    t_ = std::max(t_.load(), t_s);
    frames_ += 1;
  }
  double currentTime() const override { return t_; }
  std::shared_ptr<const Heightmap> snapshot() override {
    if (t_ < first_frame_s_) return nullptr;
    auto map = std::make_shared<Heightmap>(Heightmap::allocate(GridGeometry::covering(-0.5, 3.0, -0.5, 0.5, 0.1)));
    map->height.setZero();
    return map;
  }
  std::atomic<int> frames_{0};

 private:
  double first_frame_s_;
  bool throw_at_2s_;
  std::atomic<double> t_{-1.0};
};

// Greedy stepping planner: alternate feet, advance 0.25 m per step towards the goal, stay
// inside the regions.
PlanOutcome greedyPlan(const PlanRequest& req) {
  PlanOutcome out;
  Stance s = req.stance;
  Side side = req.first_swing;
  for (int i = 0; i < req.max_steps; ++i) {
    const Footstep& other = s.foot(opposite(side));
    double x = std::min(other.position.x() + 0.25, req.goal.x());
    double x_max = -1e9;
    for (const auto& r : req.regions->regions) x_max = std::max(x_max, r.polygon.vertices()[1].x());
    x = std::min(x, x_max - 0.02);
    if (x <= s.foot(side).position.x() + 1e-6 && x <= other.position.x() + 1e-6) break;
    Footstep f = foot(side, x, side == Side::Left ? 0.13 : -0.13);
    out.plan.steps.push_back(f);
    s.foot(side) = f;
    side = opposite(side);
  }
  out.ok = !out.plan.steps.empty();
  out.status = out.ok ? "optimal" : "infeasible: nothing to gain";
  return out;
}

ValidationOutcome checkInRegions(const PlanRequest& req, const FootstepPlan& plan) {
  for (const auto& f : plan.steps) {
    bool inside = false;
    for (const auto& r : req.regions->regions) inside |= r.containsFoot(f.position.x(), f.position.y(), f.yaw_rad);
    if (!inside) return {false, "step outside every region"};
  }
  return {true, ""};
}

LoopStages stages() {
  LoopStages s;
  s.segment = [](const Heightmap&) { return walkway(); };
  s.plan = greedyPlan;
  s.validate = checkInRegions;
  return s;
}

WalkOptions fastOptions() {
  WalkOptions o;
  o.gait.swing_duration_s = 0.5;
  o.gait.double_support_duration_s = 0.2;
  return o;
}

}  // namespace

TEST(Navigation, StanceFootholdsHoldExactlyTheFeet) {
  Stance s;
  s.left = foot(Side::Left, 1.0, 0.13);
  s.left.position.z() = 0.15;
  s.left.yaw_rad = 0.1;
  s.right = foot(Side::Right, 0.8, -0.13);
  s.right.normal = Eigen::Vector3d(0.1, 0.0, 1.0).normalized();  // a tilted top
  RegionSet set = walkway();
  addStanceFootholds(set, s);
  ASSERT_EQ(set.regions.size(), 3u);
  set.validate();
  const SafeRegion& l = set.regions[1];
  const SafeRegion& r = set.regions[2];
  EXPECT_EQ(l.id, 1);
  EXPECT_EQ(r.id, 2);
  EXPECT_TRUE(l.containsFoot(1.0, 0.13, 0.1));
  EXPECT_FALSE(l.containsFoot(1.01, 0.13, 0.1)) << "a centimetre off the foot is not known to be supported";
  EXPECT_FALSE(l.containsFoot(1.0, 0.13, 0.2)) << "nor another yaw";
  EXPECT_NEAR(l.heightAt(1.0, 0.13), 0.15, 1e-12);
  EXPECT_TRUE(r.containsFoot(0.8, -0.13, 0.0));
  EXPECT_NEAR(r.heightAt(0.8, -0.13), 0.0, 1e-12);
  EXPECT_NEAR(r.heightAt(0.801, -0.13), -0.0001, 1e-6) << "on the tilted foot's own plane";
  // A foot with a non-finite pose adds nothing.
  s.left.position.x() = std::nan("");
  RegionSet only_right;
  addStanceFootholds(only_right, s);
  EXPECT_EQ(only_right.regions.size(), 1u);
  // Bad sizes are input errors, and nothing is appended.
  RegionSet untouched;
  EXPECT_THROW(addStanceFootholds(untouched, s, 0.0), Error);
  EXPECT_THROW(addStanceFootholds(untouched, s, 0.002, -0.1), Error);
  EXPECT_THROW(addStanceFootholds(untouched, s, std::nan(""), 0.02), Error);
  EXPECT_TRUE(untouched.regions.empty());
}

TEST(Navigation, AFootPutBackOnItsOwnSpotTakesThePlaneItStandsOn) {
  // The left foot stands on a top pitched 3 deg; the plan puts it back 1 cm further and 0.05 rad
  // turned with the map's (flat) region plane.
  FootConfig fc;
  Footstep standing = foot(Side::Left, 1.0, 0.13);
  standing.position.z() = 0.15;
  standing.yaw_rad = 0.1;
  standing.normal = Eigen::Vector3d(-std::sin(degToRad(3.0)), 0.0, std::cos(degToRad(3.0)));
  Footstep step = foot(Side::Left, 1.01, 0.13);
  step.position.z() = 0.148;
  step.yaw_rad = 0.15;
  const Footstep put_back = onStanceContact(step, standing, fc, 0.03);
  EXPECT_NEAR(put_back.normal.dot(standing.normal), 1.0, 1e-12);
  const double expected_z = 0.15 + std::tan(degToRad(3.0)) * 0.01;  // on the pitched plane, 1 cm further
  EXPECT_NEAR(put_back.position.z(), expected_z, 1e-9);
  EXPECT_DOUBLE_EQ(put_back.position.x(), step.position.x());
  EXPECT_DOUBLE_EQ(put_back.position.y(), step.position.y());
  EXPECT_DOUBLE_EQ(put_back.yaw_rad, step.yaw_rad);
  // A step whose patch leaves the standing one by more than the margin keeps the map's plane:
  // 4 cm further along, or turned so far that a corner swings out.
  Footstep further = step;
  further.position.x() = 1.04;
  EXPECT_DOUBLE_EQ(onStanceContact(further, standing, fc, 0.03).normal.z(), step.normal.z());
  EXPECT_DOUBLE_EQ(onStanceContact(further, standing, fc, 0.03).position.z(), 0.148);
  Footstep turned = step;
  turned.yaw_rad = 0.1 + 0.6;
  EXPECT_DOUBLE_EQ(onStanceContact(turned, standing, fc, 0.03).position.z(), 0.148);
  // The other foot, a margin of 0 and a standing pose that is not usable change nothing.
  Footstep other = step;
  other.side = Side::Right;
  EXPECT_DOUBLE_EQ(onStanceContact(other, standing, fc, 0.03).position.z(), 0.148);
  EXPECT_DOUBLE_EQ(onStanceContact(step, standing, fc, 0.0).position.z(), 0.148);
  Footstep lost = standing;
  lost.normal = Eigen::Vector3d(1.0, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(onStanceContact(step, lost, fc, 0.03).position.z(), 0.148);
  lost = standing;
  lost.position.x() = std::nan("");
  EXPECT_DOUBLE_EQ(onStanceContact(step, lost, fc, 0.03).position.z(), 0.148);
  // The key is checked.
  AutonomyConfig c;
  c.stance_contact_margin_m = -0.01;
  test::expectConfigErrorNaming(c, "stance_contact_margin_m");
}

TEST(Navigation, GoalIsBeyondFarthestRegionAlongHeading) {
  Stance s;
  s.left = foot(Side::Left, 0, 0.3);
  s.right = foot(Side::Right, 0, 0.1);
  const Eigen::Vector2d line_origin(0.0, 0.2);
  const auto goal = navigationGoal(walkway(), line_origin, 0.0, 1.0);
  ASSERT_TRUE(goal);
  EXPECT_NEAR(goal->x(), 4.0, 1e-12);
  EXPECT_NEAR(goal->y(), 0.2, 1e-12);  // on the course line, wherever the feet are now
  EXPECT_NEAR(goal->z(), 0.0, 1e-12);
  // Heading along +y: the farthest extent is the walkway's y = 0.4 edge.
  const auto side_goal = navigationGoal(walkway(), Eigen::Vector2d(0.3, 0.0), kPi / 2, 1.0);
  EXPECT_NEAR(side_goal->y(), 1.4, 1e-12);
  EXPECT_NEAR(side_goal->x(), 0.3, 1e-12);
  EXPECT_FALSE(navigationGoal(RegionSet{}, line_origin, 0.0, 1.0));
  EXPECT_TRUE(regionsAhead(walkway(), s, 0.0, 0.1));
  s.left.position.x() = 2.95;
  EXPECT_FALSE(regionsAhead(walkway(), s, 0.0, 0.1));
  const Stance p = predictStance(s, foot(Side::Right, 0.5, -0.1));
  EXPECT_DOUBLE_EQ(p.right.position.x(), 0.5);
  EXPECT_DOUBLE_EQ(p.left.position.x(), 2.95);
}

TEST(Navigation, PlannerSeesOnlyRegionsWithinReachAndAlongTheHeading) {
  RegionSet all;
  all.regions.push_back(boxRegion(3, -0.3, 0.3, -0.3, 0.3, 0.0));  // under the feet
  all.regions.push_back(boxRegion(5, 2.0, 2.4, -0.1, 0.1, 0.15));  // 2.0 m ahead: kept
  all.regions.push_back(boxRegion(7, 3.2, 3.6, -0.1, 0.1, 0.15));  // 3.2 m ahead: beyond reach
  SafeRegion across = boxRegion(9, 1.0, 1.4, -0.1, 0.1, 0.15);     // only for a foot turned 90 deg
  across.yaw_min_rad = kPi / 2 - 0.4;
  across.yaw_max_rad = kPi / 2 + 0.4;
  all.regions.push_back(across);
  SafeRegion wrapped = boxRegion(11, 1.0, 1.4, -0.1, 0.1, 0.15);   // yaw interval given near 2 pi
  wrapped.yaw_min_rad = 2 * kPi - 0.4;
  wrapped.yaw_max_rad = 2 * kPi + 0.4;
  all.regions.push_back(wrapped);
  Stance s;
  s.left = foot(Side::Left, 0, 0.13);
  s.right = foot(Side::Right, 0, -0.13);
  auto ids = [](const RegionSet& set) {
    std::vector<int> v;
    for (const auto& r : set.regions) v.push_back(r.id);
    return v;
  };
  EXPECT_EQ(ids(regionsWithinReach(all, s, 0.0, 2.5, kPi / 4)), (std::vector<int>{3, 5, 11}));
  // A wide yaw window admits the crossing region; a short reach drops the far block.
  EXPECT_EQ(ids(regionsWithinReach(all, s, 0.0, 1.5, kPi / 2)), (std::vector<int>{3, 9, 11}));
  // The regions under the feet stay even when nothing else is near.
  s.left.region_id = 7;
  EXPECT_EQ(ids(regionsWithinReach(all, s, 0.0, 0.1, 0.0)), (std::vector<int>{3, 7}));
}

TEST(Navigation, SegmentationWindowCropsTheSnapshotAroundTheStance) {
  auto map = Heightmap::allocate(GridGeometry::covering(-0.5, 3.5, -2.0, 2.0, 0.01));
  for (int r = 0; r < map.geometry.rows; ++r)
    for (int c = 0; c < map.geometry.cols; ++c) {
      const Eigen::Vector2d xy = map.geometry.cellCenter(r, c);
      map.height(r, c) = static_cast<float>(xy.x() + 10 * xy.y());
      map.observations(r, c) = r + c;
    }
  Stance s;
  s.left = foot(Side::Left, 1.0, 0.13);
  s.right = foot(Side::Right, 1.0, -0.13);
  const Heightmap crop = cropToWindow(map, s, 0.0, 0.5, 2.0, 1.0);
  EXPECT_NEAR(crop.geometry.xMin(), 0.5, 1e-9);
  EXPECT_NEAR(crop.geometry.xMax(), 3.0, 1e-9);
  EXPECT_NEAR(crop.geometry.yMin(), -1.0, 1e-9);
  EXPECT_NEAR(crop.geometry.yMax(), 1.0, 1e-9);
  for (int r = 0; r < crop.geometry.rows; r += 13)
    for (int c = 0; c < crop.geometry.cols; c += 17) {
      const Eigen::Vector2d xy = crop.geometry.cellCenter(r, c);
      EXPECT_NEAR(crop.height(r, c), xy.x() + 10 * xy.y(), 1e-4);  // same cells, same values
    }
  // Walking along +y the window turns with the heading; past the map's edge it is clipped.
  const Heightmap side = cropToWindow(map, s, kPi / 2, 0.5, 5.0, 0.3);
  EXPECT_NEAR(side.geometry.xMin(), 0.7, 1e-9);
  EXPECT_NEAR(side.geometry.xMax(), 1.3, 1e-9);
  EXPECT_NEAR(side.geometry.yMin(), -0.5, 1e-9);
  EXPECT_NEAR(side.geometry.yMax(), 2.0, 1e-9);
  // A window beside the map has nothing known in it, and is not an error.
  s.left.position.x() = s.right.position.x() = 20.0;
  EXPECT_DOUBLE_EQ(cropToWindow(map, s, 0.0, 0.5, 2.0, 1.0).coverage(), 0.0);
}

TEST(WalkingLoop, WalksToTheEndWithoutStoppingAndNeverTouchesTheSwingStep) {
  ExactRobot robot;
  FakePerception perception;
  const WalkResult r = runWalkingLoop(robot, perception, stages(), fastOptions());
  EXPECT_TRUE(r.reached_end) << r.halt_reason;
  EXPECT_EQ(r.stops, 0);
  EXPECT_EQ(r.unsafe_steps, 0);
  EXPECT_EQ(r.late_plans, 0);
  EXPECT_FALSE(r.fell);
  ASSERT_GE(r.steps.size(), 10u);
  EXPECT_GT(r.steps.back().landed.position.x(), 2.5);  // got near the end of the walkway
  // Sides alternate, starting with the left foot.
  for (std::size_t i = 0; i < r.steps.size(); ++i)
    EXPECT_EQ(r.steps[i].target.side, i % 2 == 0 ? Side::Left : Side::Right) << i;
  // Each executed step is the first step of the latest plan accepted before its liftoff
  // (replanning replaced only what came after the swing step).
  std::size_t replan_index = 0;
  const FootstepPlan* current = nullptr;
  std::size_t next_in_plan = 0;
  for (std::size_t i = 0; i < r.steps.size(); ++i) {
    while (replan_index < r.replans.size() && r.replans[replan_index].executed_steps <= static_cast<int>(i) &&
           (r.replans[replan_index].while_standing || r.replans[replan_index].executed_steps < static_cast<int>(i))) {
      if (r.replans[replan_index].accepted) {
        current = &r.replans[replan_index].outcome.plan;
        next_in_plan = 0;
      }
      ++replan_index;
    }
    ASSERT_NE(current, nullptr);
    ASSERT_LT(next_in_plan, current->steps.size());
    EXPECT_TRUE(r.steps[i].target.position.isApprox(current->steps[next_in_plan].position)) << "step " << i;
    ++next_in_plan;
  }
  // Liftoffs are spaced by swing + double support on the simulated clock.
  // The first frame arrives at 0.1 s: the robot plans at 0.2 s (one double support of waiting)
  // and lifts off after its weight shift.
  EXPECT_NEAR(robot.liftoffs[0], 0.4, 1e-12);
  EXPECT_NEAR(robot.liftoffs[1] - robot.liftoffs[0], 0.7, 1e-12);
  EXPECT_EQ(r.latency_ms.size(), r.steps.size());
  std::size_t planned = 0;  // replans that reached the planner (not end of course)
  for (const auto& ev : r.replans) planned += (ev.regions && !ev.end_of_course) ? 1 : 0;
  EXPECT_EQ(r.profiler->stats("plan").count, planned);
  EXPECT_TRUE(r.replans.back().end_of_course);
  ASSERT_TRUE(r.final_map);
}

TEST(WalkingLoop, FinishLineEndsTheWalkAtTheNextDoubleSupport) {
  ExactRobot robot;
  FakePerception perception;
  WalkOptions o = fastOptions();
  // The walkway goes on to x = 3 m; the finish line is at 1.2 m.
  o.finished = [&] {
    const Stance s = robot.stanceEstimate();
    return s.left.position.x() > 1.2 && s.right.position.x() > 1.2;
  };
  const WalkResult r = runWalkingLoop(robot, perception, stages(), o);
  EXPECT_TRUE(r.reached_end);
  EXPECT_EQ(r.halt_reason, "finish line crossed");
  EXPECT_EQ(r.stops, 0);
  ASSERT_GE(r.steps.size(), 3u);
  // Both feet past the line at the end, and not yet before the last step (the foot that moved
  // last stood where the step two before, same side, had put it).
  const Stance end = robot.stanceEstimate();
  EXPECT_GT(std::min(end.left.position.x(), end.right.position.x()), 1.2);
  Stance before = end;
  before.foot(r.steps.back().target.side) = r.steps[r.steps.size() - 3].landed;
  EXPECT_LE(std::min(before.left.position.x(), before.right.position.x()), 1.2);
  EXPECT_LT(end.midpoint().x(), 2.0);  // well short of the walkway's end
}

TEST(WalkingLoop, DeterministicAcrossRuns) {
  ExactRobot a, b;
  FakePerception pa, pb;
  const WalkResult ra = runWalkingLoop(a, pa, stages(), fastOptions());
  const WalkResult rb = runWalkingLoop(b, pb, stages(), fastOptions());
  ASSERT_EQ(ra.steps.size(), rb.steps.size());
  for (std::size_t i = 0; i < ra.steps.size(); ++i)
    EXPECT_EQ(ra.steps[i].landed.position, rb.steps[i].landed.position);
  EXPECT_DOUBLE_EQ(ra.sim_time_s, rb.sim_time_s);
}

// On the simulated clock a replanning runs alone: perception (the simulator's renderer, stereo
// and fusion in a walk) waits until it is done, so latency_ms measures the replanning. Asked to,
// perception keeps running meanwhile; the steps are the same either way.
TEST(WalkingLoop, OnTheSimulatedClockPerceptionWaitsWhileAReplanningRuns) {
  std::vector<WalkResult> results;
  for (const bool overlap : {false, true}) {
    ExactRobot robot;
    FakePerception perception;
    LoopStages s = stages();
    int moved = 0, liftoff_replans = 0;  // the plan stage runs on one thread at a time
    s.plan = [&](const PlanRequest& req) {
      // A liftoff's replanning (the first plan is made standing) starts with perception at the
      // liftoff time; perception is past it by the end only if it ran meanwhile. 20 ms of
      // "planning"; with the overlap on, up to 500 ms until it is first seen past it (a loaded
      // machine may not schedule the perception thread sooner).
      const double liftoff_s = robot.liftoffs.empty() ? -1.0 : robot.liftoffs.back();
      auto advanced = [&] { return perception.currentTime() > liftoff_s + 1e-9; };
      const auto start = std::chrono::steady_clock::now();
      const auto wait = std::chrono::milliseconds(overlap && moved == 0 ? 500 : 20);
      do std::this_thread::sleep_for(std::chrono::milliseconds(1));
      while (std::chrono::steady_clock::now() - start < wait && !(overlap && moved == 0 && advanced()));
      if (req.previous) {
        ++liftoff_replans;
        if (advanced()) ++moved;
      }
      return greedyPlan(req);
    };
    WalkOptions o = fastOptions();
    o.autonomy.perception_while_planning = overlap;
    results.push_back(runWalkingLoop(robot, perception, s, o));
    ASSERT_GT(liftoff_replans, 4);
    if (overlap)
      EXPECT_GT(moved, 0) << "perception ran meanwhile";
    else
      EXPECT_EQ(moved, 0) << "perception advanced during " << moved << " of " << liftoff_replans << " replannings";
  }
  ASSERT_EQ(results[0].steps.size(), results[1].steps.size());
  for (std::size_t i = 0; i < results[0].steps.size(); ++i)
    EXPECT_EQ(results[0].steps[i].landed.position, results[1].steps[i].landed.position);
  EXPECT_DOUBLE_EQ(results[0].sim_time_s, results[1].sim_time_s);
}

TEST(WalkingLoop, EveryReplanningIsReportedWithTheMapWindowItSegmented) {
  ExactRobot robot;
  FakePerception perception;
  WalkOptions o = fastOptions();
  std::vector<double> times;
  int with_map = 0;
  o.on_replan = [&](const ReplanEvent& ev) {
    times.push_back(ev.time_s);
    if (!ev.segment_input) return;
    ++with_map;
    // The window is the crop around the predicted stance, not the whole map.
    const Heightmap expected = cropToWindow(*perception.snapshot(), ev.predicted_stance, o.autonomy.heading_rad,
                                            o.autonomy.segment_behind_m, o.autonomy.plan_reach_m, o.autonomy.segment_half_width_m);
    EXPECT_EQ(ev.segment_input->geometry.rows, expected.geometry.rows);
    EXPECT_EQ(ev.segment_input->geometry.cols, expected.geometry.cols);
    EXPECT_TRUE(ev.segment_input->geometry.origin.isApprox(expected.geometry.origin));
  };
  const WalkResult r = runWalkingLoop(robot, perception, stages(), o);
  ASSERT_EQ(times.size(), r.replans.size());
  for (std::size_t i = 0; i < times.size(); ++i) EXPECT_DOUBLE_EQ(times[i], r.replans[i].time_s) << i;
  EXPECT_GE(with_map, static_cast<int>(r.steps.size()));
  // The windows are released once reported, and never kept without the callback.
  for (const auto& ev : r.replans) EXPECT_FALSE(ev.segment_input);
  ExactRobot robot2;
  FakePerception perception2;
  const WalkResult plain = runWalkingLoop(robot2, perception2, stages(), fastOptions());
  for (const auto& ev : plain.replans) EXPECT_FALSE(ev.segment_input);
}

TEST(WalkingLoop, WaitsForTheFirstObservationWithoutCountingAStop) {
  ExactRobot robot;
  FakePerception perception(/*first_frame_s=*/0.5);  // nothing seen for the first 0.5 s
  const WalkResult r = runWalkingLoop(robot, perception, stages(), fastOptions());
  EXPECT_TRUE(r.reached_end) << r.halt_reason;
  EXPECT_EQ(r.stops, 0);
  ASSERT_GE(r.replans.size(), 2u);
  EXPECT_FALSE(r.replans[0].accepted);
  EXPECT_EQ(r.replans[0].validation.reason, "no terrain observed yet");
  EXPECT_GT(robot.liftoffs.front(), 0.5 - 1e-9);
}

TEST(WalkingLoop, RejectedPlansKeepTheQueueAndAnEmptyQueueIsAStop) {
  ExactRobot robot;
  FakePerception perception;
  LoopStages s = stages();
  std::atomic<int> calls{0};
  // Every plan made during a swing is invalid: the robot walks out its first plan, stops, and
  // replans while standing.
  s.validate = [&calls](const PlanRequest& req, const FootstepPlan& plan) {
    return ++calls % 10 == 1 ? checkInRegions(req, plan) : ValidationOutcome{false, "test: rejected"};
  };
  WalkOptions o = fastOptions();
  o.autonomy.max_steps = 20;
  const WalkResult r = runWalkingLoop(robot, perception, s, o);
  EXPECT_GT(r.rejected_plans, 0);
  EXPECT_GT(r.stops, 0);
  EXPECT_EQ(r.unsafe_steps, 0);
  for (const auto& ev : r.replans) {
    if (!ev.accepted && !ev.end_of_course && ev.outcome.ok) {
      EXPECT_EQ(ev.validation.reason, "test: rejected");
    }
  }
}

TEST(WalkingLoop, StuckWhenEveryPlanFails) {
  ExactRobot robot;
  FakePerception perception;
  LoopStages s = stages();
  s.plan = [](const PlanRequest&) { return PlanOutcome{false, {}, "infeasible: goal unreachable", Json::object()}; };
  const WalkResult r = runWalkingLoop(robot, perception, s, fastOptions());
  EXPECT_FALSE(r.reached_end);
  EXPECT_TRUE(r.steps.empty());
  EXPECT_NE(r.halt_reason.find("stuck"), std::string::npos) << r.halt_reason;
  EXPECT_NE(r.halt_reason.find("goal unreachable"), std::string::npos) << r.halt_reason;
}

TEST(WalkingLoop, WhileStandingAFailedPlanIsRetriedWithTheOtherFootFirst) {
  // The left foot cannot move first (say it was left behind on a higher top); the right one can.
  // Standing, the loop tries the other foot after a failure instead of giving up on the first.
  LoopStages s = stages();
  std::atomic<int> min_steps_seen{0};
  s.plan = [&min_steps_seen](const PlanRequest& req) {
    min_steps_seen = req.min_steps;
    if (req.first_swing == Side::Left && req.stance.left.position.x() < 0.01)
      return PlanOutcome{false, {}, "infeasible: no region is within one step of the right stance foot", Json::object()};
    return greedyPlan(req);
  };
  WalkOptions o = fastOptions();
  o.first_swing = Side::Left;
  ExactRobot robot;
  FakePerception perception;
  const WalkResult r = runWalkingLoop(robot, perception, s, o);
  EXPECT_TRUE(r.reached_end) << r.halt_reason;
  std::size_t first_accepted = 0;
  while (first_accepted < r.replans.size() && !r.replans[first_accepted].accepted) ++first_accepted;
  ASSERT_LT(first_accepted, r.replans.size());
  ASSERT_GE(first_accepted, 1u);
  const ReplanEvent& failed = r.replans[first_accepted - 1];
  EXPECT_EQ(failed.first_swing, Side::Left);
  EXPECT_NE(failed.outcome.status.find("no region is within one step"), std::string::npos) << failed.outcome.status;
  EXPECT_EQ(r.replans[first_accepted].first_swing, Side::Right);
  ASSERT_FALSE(r.steps.empty());
  EXPECT_EQ(r.steps.front().target.side, Side::Right);
  EXPECT_EQ(r.stops, 0);
  EXPECT_EQ(min_steps_seen.load(), AutonomyConfig{}.plan_min_steps);
}

TEST(WalkingLoop, ValidatedPlansAreRefinedBeforeTheyAreQueued) {
  // The refine stage sees only validated plans, and the robot executes the refined steps.
  LoopStages s = stages();
  std::atomic<int> refined{0};
  s.refine = [&refined](const PlanRequest& req, const FootstepPlan& plan) {
    EXPECT_TRUE(checkInRegions(req, plan).valid);
    ++refined;
    FootstepPlan out = plan;
    for (auto& f : out.steps) f.normal = Eigen::Vector3d(0.0, 0.1, 1.0).normalized();
    return out;
  };
  ExactRobot robot;
  FakePerception perception;
  const WalkResult r = runWalkingLoop(robot, perception, s, fastOptions());
  EXPECT_TRUE(r.reached_end) << r.halt_reason;
  ASSERT_FALSE(r.steps.empty());
  for (const auto& step : r.steps) EXPECT_NEAR(step.target.normal.y(), 0.1 / std::sqrt(1.01), 1e-12);
  int accepted = 0;
  for (const auto& ev : r.replans) accepted += ev.accepted;
  EXPECT_GE(refined.load(), accepted);
}

TEST(WalkingLoop, LatePlansInRealtimeAreDroppedAndCounted) {
  ExactRobot robot(0.05, 0.02);
  FakePerception perception;
  LoopStages s = stages();
  std::atomic<int> calls{0};
  s.plan = [&calls](const PlanRequest& req) {
    if (++calls > 1) std::this_thread::sleep_for(std::chrono::milliseconds(120));  // slower than a swing
    return greedyPlan(req);
  };
  WalkOptions o;
  o.gait.swing_duration_s = 0.05;
  o.gait.double_support_duration_s = 0.02;
  o.autonomy.realtime = true;
  o.autonomy.max_steps = 12;
  const WalkResult r = runWalkingLoop(robot, perception, s, o);
  EXPECT_GT(r.late_plans, 0);
  EXPECT_GT(r.stops, 0);  // the first plan's 8 steps ran out while later plans were late
  for (const auto& ev : r.replans) {
    if (ev.late) {
      EXPECT_FALSE(ev.accepted);
    }
  }
  EXPECT_GE(r.steps.size(), 8u);
  EXPECT_GT(perception.frames_.load(), 3);
}

TEST(WalkingLoop, PerceptionFailurePropagatesWithoutHanging) {
  ExactRobot robot;
  FakePerception perception(0.1, /*throw_at_2s=*/true);
  EXPECT_THROW(runWalkingLoop(robot, perception, stages(), fastOptions()), Error);
}

TEST(WalkingLoop, InvalidOptionsAreConfigErrors) {
  ExactRobot robot;
  FakePerception perception;
  WalkOptions o = fastOptions();
  o.autonomy.plan_steps = 0;
  EXPECT_THROW(runWalkingLoop(robot, perception, stages(), o), Error);
  WalkOptions progress = fastOptions();
  progress.autonomy.min_progress_m = 0.0;
  EXPECT_THROW(runWalkingLoop(robot, perception, stages(), progress), Error);
  progress = fastOptions();
  progress.autonomy.max_steps_without_progress = -1;
  EXPECT_THROW(runWalkingLoop(robot, perception, stages(), progress), Error);
  progress = fastOptions();
  progress.autonomy.plan_min_steps = progress.autonomy.plan_steps + 1;
  EXPECT_THROW(runWalkingLoop(robot, perception, stages(), progress), Error);
  LoopStages incomplete;
  EXPECT_THROW(runWalkingLoop(robot, perception, incomplete, fastOptions()), Error);
}

TEST(WalkingLoop, GivesUpWhenNoTerrainIsEverSeen) {
  ExactRobot robot;
  FakePerception perception(/*first_frame_s=*/1e9);  // never sees anything
  WalkOptions o = fastOptions();
  o.autonomy.max_wait_for_map_s = 2.0;
  const WalkResult r = runWalkingLoop(robot, perception, stages(), o);
  EXPECT_TRUE(r.steps.empty());
  EXPECT_FALSE(r.reached_end);
  EXPECT_NE(r.halt_reason.find("no steppable terrain"), std::string::npos) << r.halt_reason;
  EXPECT_LT(r.sim_time_s, 3.0);
}

TEST(WalkingLoop, TerrainSeenAheadWithoutRegionsIsNotTheEndOfTheCourse) {
  // The map is known to x = 3 but only the first metre is steppable: the robot walks to the end
  // of that region, then waits for the rest instead of declaring the course finished.
  ExactRobot robot;
  FakePerception perception;
  LoopStages s = stages();
  s.segment = [](const Heightmap&) {
    RegionSet set;
    set.regions.push_back(boxRegion(0, -0.5, 1.0, -0.4, 0.4, 0.0));
    return set;
  };
  WalkOptions o = fastOptions();
  o.autonomy.max_wait_for_map_s = 2.0;
  const WalkResult r = runWalkingLoop(robot, perception, s, o);
  EXPECT_FALSE(r.reached_end) << r.halt_reason;
  EXPECT_NE(r.halt_reason.find("no steppable terrain"), std::string::npos) << r.halt_reason;
  ASSERT_FALSE(r.steps.empty());
  bool waited = false;
  for (const auto& ev : r.replans) waited = waited || ev.waiting_for_terrain;
  EXPECT_TRUE(waited);
}

TEST(WalkingLoop, SteppingInPlaceAtADeadEndHaltsAsStuck) {
  // A planner whose best plan is a step in place (a dead end: nothing reachable ahead) must not
  // keep the robot marking time until the step limit.
  ExactRobot robot;
  FakePerception perception;
  LoopStages s = stages();
  s.plan = [](const PlanRequest& req) {
    PlanOutcome out;
    const Footstep& f = req.stance.foot(req.first_swing);
    out.plan.steps.push_back(foot(req.first_swing, f.position.x(), f.position.y()));
    out.ok = true;
    out.status = "optimal";
    return out;
  };
  WalkOptions o = fastOptions();
  o.autonomy.max_steps = 100;
  o.autonomy.max_steps_without_progress = 6;
  o.autonomy.vantage_after_steps = 0;  // no backing away: this test is about the halt
  const WalkResult r = runWalkingLoop(robot, perception, s, o);
  EXPECT_FALSE(r.reached_end);
  EXPECT_EQ(r.steps.size(), 6u);
  EXPECT_NE(r.halt_reason.find("without"), std::string::npos) << r.halt_reason;
  EXPECT_NE(r.halt_reason.find("stuck"), std::string::npos) << r.halt_reason;

  // Walking on (0.25 m per step) never trips it.
  ExactRobot walker;
  FakePerception perception2;
  const WalkResult w = runWalkingLoop(walker, perception2, stages(), o);
  EXPECT_TRUE(w.reached_end) << w.halt_reason;
}

namespace {
// A planner at a dead end that opens only once seen from farther back: towards a goal behind
// the stance it steps back 0.15 m; ahead it steps in place until the stance has been at
// x <= -0.25 (after which the ground ahead is "seen" and it walks on), or forever if `never`.
LoopStages deadEndStages(std::shared_ptr<std::atomic<bool>> seen, bool never) {
  LoopStages s = stages();
  s.plan = [seen, never](const PlanRequest& req) {
    const double mid_x = req.stance.midpoint().x();
    if (mid_x <= -0.25 && !never) *seen = true;
    if (*seen) return greedyPlan(req);
    PlanOutcome out;
    const Footstep& f = req.stance.foot(req.first_swing);
    const double x = req.goal.x() < mid_x - 0.05 ? f.position.x() - 0.15 : f.position.x();
    out.plan.steps.push_back(foot(req.first_swing, x, f.position.y()));
    out.ok = true;
    out.status = "optimal";
    return out;
  };
  return s;
}
}  // namespace

TEST(WalkingLoop, BacksAwayFromADeadEndToLookAgain) {
  ExactRobot robot;
  FakePerception perception;
  auto seen = std::make_shared<std::atomic<bool>>(false);
  WalkOptions o = fastOptions();
  o.autonomy.max_steps = 100;
  o.autonomy.vantage_after_steps = 4;
  o.autonomy.vantage_backoff_m = 0.3;
  const WalkResult r = runWalkingLoop(robot, perception, deadEndStages(seen, false), o);
  EXPECT_TRUE(r.reached_end) << r.halt_reason;
  EXPECT_EQ(r.vantage_backoffs, 1);
  EXPECT_TRUE(*seen);
  int vantage_plans = 0;
  for (const auto& ev : r.replans) vantage_plans += ev.vantage && ev.accepted;
  EXPECT_GE(vantage_plans, 2) << "the back-off is planned, step by step, towards the goal behind";
  EXPECT_GT(robot.stanceEstimate().midpoint().x(), 2.5) << "and the walk goes on to the end";
}

TEST(WalkingLoop, ADeadEndThatStaysClosedStillHaltsAfterTheBackOffs) {
  ExactRobot robot;
  FakePerception perception;
  WalkOptions o = fastOptions();
  o.autonomy.max_steps = 200;
  o.autonomy.max_steps_without_progress = 10;
  o.autonomy.vantage_after_steps = 3;
  o.autonomy.max_vantage_backoffs = 2;
  const WalkResult r = runWalkingLoop(robot, perception, deadEndStages(std::make_shared<std::atomic<bool>>(false), true), o);
  EXPECT_FALSE(r.reached_end);
  EXPECT_EQ(r.vantage_backoffs, 2);
  EXPECT_NE(r.halt_reason.find("stuck"), std::string::npos) << r.halt_reason;
  EXPECT_LT(r.steps.size(), 60u);
  // Bad values are config errors naming the key.
  AutonomyConfig c;
  c.vantage_backoff_m = 0.0;
  test::expectConfigErrorNaming(c, "vantage_backoff_m");
  c = AutonomyConfig{};
  c.vantage_after_steps = -1;
  test::expectConfigErrorNaming(c, "vantage_after_steps");
  c = AutonomyConfig{};
  c.max_vantage_backoffs = -1;
  test::expectConfigErrorNaming(c, "max_vantage_backoffs");
}

TEST(WalkingLoop, PlansThatFailWhileStandingBackAwayBeforeGivingUp) {
  // Nothing past x = 1 can be planned until the stance has stood 0.2 m back from where the robot
  // stopped (the ground past the toes comes into view); towards a goal behind, it steps back.
  struct State {
    double stopped_x = 1e9;
    bool seen = false;
  };
  auto wallStages = [](const std::shared_ptr<State>& state) {
    LoopStages s = stages();
    s.plan = [state](const PlanRequest& req) {
      const double mid_x = req.stance.midpoint().x();
      if (state->stopped_x < 1e9 && mid_x <= state->stopped_x - 0.2) state->seen = true;
      if (req.goal.x() < mid_x - 0.05) {
        PlanOutcome out;
        const Footstep& f = req.stance.foot(req.first_swing);
        out.plan.steps.push_back(foot(req.first_swing, f.position.x() - 0.15, f.position.y()));
        out.ok = true;
        out.status = "optimal";
        return out;
      }
      if (state->seen) return greedyPlan(req);
      PlanRequest walled = req;
      walled.goal.x() = std::min(req.goal.x(), 1.0);
      PlanOutcome out = greedyPlan(walled);
      if (!out.ok) state->stopped_x = std::min(state->stopped_x, mid_x);
      return out;
    };
    return s;
  };
  WalkOptions o = fastOptions();
  o.autonomy.max_steps = 100;
  o.autonomy.vantage_backoff_m = 0.3;
  auto state = std::make_shared<State>();
  ExactRobot robot;
  FakePerception perception;
  const WalkResult r = runWalkingLoop(robot, perception, wallStages(state), o);
  EXPECT_TRUE(r.reached_end) << r.halt_reason;
  EXPECT_EQ(r.vantage_backoffs, 1);
  EXPECT_TRUE(state->seen);
  EXPECT_GT(robot.stanceEstimate().midpoint().x(), 2.5);

  // Without backing away the same walk halts at the wall.
  o.autonomy.vantage_after_steps = 0;
  ExactRobot robot2;
  FakePerception perception2;
  const WalkResult r2 = runWalkingLoop(robot2, perception2, wallStages(std::make_shared<State>()), o);
  EXPECT_FALSE(r2.reached_end);
  EXPECT_EQ(r2.vantage_backoffs, 0);
  EXPECT_NE(r2.halt_reason.find("failed while standing"), std::string::npos) << r2.halt_reason;
  EXPECT_LT(robot2.stanceEstimate().midpoint().x(), 1.05);
}

TEST(WalkingLoop, AFailedPlanIsRetriedWithTheStanceFootholds) {
  // The map under the feet is gone (no region holds them) and nothing else is within a step:
  // this planner fails unless a region holds the swing foot where it is, and then steps in place.
  auto plan = [](const PlanRequest& req) {
    PlanOutcome out;
    const Footstep& f = req.stance.foot(req.first_swing);
    for (const auto& r : req.regions->regions)
      if (r.containsFoot(f.position.x(), f.position.y(), f.yaw_rad)) {
        Footstep again = f;
        again.region_id = r.id;
        out.plan.steps.push_back(again);
        out.ok = true;
        out.status = "optimal";
        return out;
      }
    out.status = "infeasible: no region is within one step";
    return out;
  };
  LoopStages s = stages();
  s.segment = [](const Heightmap&) {
    RegionSet far;
    far.regions.push_back(boxRegion(0, 1.5, 3.0, -0.4, 0.4, 0.0));
    return far;
  };
  s.plan = plan;
  WalkOptions o = fastOptions();
  o.autonomy.max_steps = 100;
  o.autonomy.max_steps_without_progress = 8;
  o.autonomy.vantage_after_steps = 0;
  {
    ExactRobot robot;
    FakePerception perception;
    const WalkResult r = runWalkingLoop(robot, perception, s, o);
    EXPECT_EQ(r.steps.size(), 8u) << "marks time on its footholds until the dead-end limit: " << r.halt_reason;
    int retried = 0;
    for (const auto& ev : r.replans) retried += ev.used_footholds && ev.accepted;
    EXPECT_GE(retried, 7);
  }
  {
    o.autonomy.stance_footholds = false;
    ExactRobot robot;
    FakePerception perception;
    const WalkResult r = runWalkingLoop(robot, perception, s, o);
    EXPECT_TRUE(r.steps.empty());
    EXPECT_NE(r.halt_reason.find("consecutive plans failed"), std::string::npos) << r.halt_reason;
  }
}
