#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "common/run_cli.hpp"
#include "footfall/core/error.hpp"
#include "footfall/io/plan_json.hpp"
#include "footfall/io/regions_json.hpp"
#include "footfall/planning/planner.hpp"
#include "footfall/planning/random_problems.hpp"

using namespace footfall;
using namespace footfall::planning;

namespace {

PlanOptions testOptions() {
  PlanOptions o;
  o.config.time_limit_s = 20.0;
  return o;
}

Footstep foot(Side side, double x, double y, double z = 0.0, double yaw = 0.0) {
  Footstep f;
  f.side = side;
  f.position = Eigen::Vector3d(x, y, z);
  f.yaw_rad = yaw;
  return f;
}

FootstepProblem stance(RegionSet regions, Eigen::Vector3d goal, int max_steps) {
  FootstepProblem p;
  p.regions = std::move(regions);
  p.start_left = foot(Side::Left, 0.0, 0.13);
  p.start_right = foot(Side::Right, 0.0, -0.13);
  p.goal_xy_yaw = goal;
  p.max_steps = max_steps;
  return p;
}

SafeRegion block(int id, double x, double y, double z, double sx, double sy) {
  return blockRegion(id, x, y, z, sx, sy, 0, 0, -0.4, 0.4, FootConfig{});
}

void expectValid(const FootstepProblem& p, const PlanResult& r, const PlanOptions& o) {
  ASSERT_TRUE(r.hasPlan()) << toString(r.status) << ": " << r.reason;
  const PlanValidation v = validatePlan(p, r.plan.steps, o.robot);
  EXPECT_TRUE(v.valid) << (v.reasons.empty() ? "" : v.reasons.front());
  const auto cost = evaluatePlanCost(p, o, r.plan.steps);
  ASSERT_TRUE(cost);
  EXPECT_NEAR(*cost, r.objective, 1e-6 * std::max(1.0, r.objective));
}

}  // namespace

TEST(Planner, RandomBlockFieldsAreSolvedOptimallyAndValid) {
  const PlanOptions opt = testOptions();
  int optimal = 0;
  for (int seed = 1; seed <= 12; ++seed) {
    const FootstepProblem p = randomBlockProblem(static_cast<std::uint64_t>(seed), 2 + seed % 4, 3 + seed % 10, opt.robot);
    const PlanResult r = planFootsteps(p, opt);
    expectValid(p, r, opt);
    if (r.status == PlanStatus::Optimal) {
      ++optimal;
      EXPECT_LE(r.gap, opt.config.mip_gap + 1e-12);
      EXPECT_LE(r.lower_bound, r.objective + 1e-9);
    }
  }
  EXPECT_EQ(optimal, 12);
}

TEST(Planner, SteppingStonesForceAWideStep) {
  // Two narrow stones side by side, 0.34 m apart, short of the goal: getting close puts one foot
  // on each, a stance much wider than nominal.
  RegionSet set;
  set.regions.push_back(block(0, 0.0, 0.0, 0.0, 0.45, 0.6));
  set.regions.push_back(block(1, 0.4, 0.17, 0.05, 0.3, 0.2));   // left stone
  set.regions.push_back(block(2, 0.4, -0.17, 0.05, 0.3, 0.2));  // right stone
  const PlanOptions opt = testOptions();
  const FootstepProblem p = stance(set, Eigen::Vector3d(1.2, 0.0, 0.0), 6);
  const PlanResult r = planFootsteps(p, opt);
  expectValid(p, r, opt);
  EXPECT_EQ(r.status, PlanStatus::Optimal);
  double widest = 0;
  bool used1 = false, used2 = false;
  const Footstep* prev = &p.start_right;
  for (const auto& s : r.plan.steps) {
    widest = std::max(widest, std::abs(s.position.y() - prev->position.y()));
    used1 = used1 || s.region_id == 1;
    used2 = used2 || s.region_id == 2;
    prev = &s;
  }
  EXPECT_TRUE(used1 && used2);
  EXPECT_GT(widest, opt.robot.step.width_nominal_m + 0.05);
  // The feet end as far forward as the stones allow, one on each.
  ASSERT_GE(r.plan.steps.size(), 2u);
  EXPECT_NE(r.plan.steps.back().region_id, r.plan.steps[r.plan.steps.size() - 2].region_id);
  EXPECT_NEAR(r.plan.steps.back().position.x(), set.regions[1].b(0), 1e-4);
}

TEST(Planner, DeadEndGetsAsCloseAsItCan) {
  RegionSet set;
  set.regions.push_back(block(0, 0.0, 0.0, 0.0, 0.45, 0.6));
  set.regions.push_back(block(1, 0.45, 0.0, 0.0, 0.4, 0.6));
  const PlanOptions opt = testOptions();
  const FootstepProblem p = stance(set, Eigen::Vector3d(3.0, 0.0, 0.0), 6);
  const PlanResult r = planFootsteps(p, opt);
  expectValid(p, r, opt);
  EXPECT_EQ(r.status, PlanStatus::Optimal);
  // Both feet end at the far edge of the last block (x max of its shrunk region).
  const double x_max = set.regions[1].b(0);
  const auto& steps = r.plan.steps;
  ASSERT_GE(steps.size(), 2u);
  EXPECT_NEAR(steps.back().position.x(), x_max, 1e-4);
  EXPECT_NEAR(steps[steps.size() - 2].position.x(), x_max, 1e-4);
  EXPECT_LT(steps.size(), 6u);  // extra steps cost without bringing the feet closer
}

TEST(Planner, MinStepsRefusesAStepThatLeavesTheOtherFootNowhere) {
  // A foot-sized stone ahead of the right foot and nothing under the feet: stepping onto it gets
  // closer to the goal, but then the left foot has no region within reach.
  RegionSet stone;
  stone.regions.push_back(block(0, 0.3, -0.13, 0.0, 0.3, 0.2));
  PlanOptions opt = testOptions();
  opt.config.astar_fallback = false;
  FootstepProblem p = stance(stone, Eigen::Vector3d(2.0, 0.0, 0.0), 4);
  p.first_side = Side::Right;
  const PlanResult one = planFootsteps(p, opt);
  expectValid(p, one, opt);
  ASSERT_EQ(one.plan.steps.size(), 1u);
  EXPECT_EQ(one.plan.steps.front().region_id, 0);
  p.min_steps = 2;
  for (const char* solver : {"native", "bonmin", "cbc", "astar"}) {
    opt.config.solver = solver;
    const PlanResult r = planFootsteps(p, opt);
    EXPECT_FALSE(r.hasPlan()) << solver << " returned " << r.plan.steps.size() << " steps";
  }
  // With the floor under the feet the left foot can follow: every backend plans at least 2 steps.
  RegionSet with_floor = stone;
  with_floor.regions.push_back(block(1, 0.0, 0.0, 0.0, 0.45, 0.6));
  p.regions = with_floor;
  for (const char* solver : {"native", "bonmin", "cbc", "astar"}) {
    opt.config.solver = solver;
    const PlanResult r = planFootsteps(p, opt);
    expectValid(p, r, opt);
    EXPECT_GE(r.plan.steps.size(), 2u) << solver;
  }
  opt.config.solver = "native";
  const PlanResult r = planFootsteps(p, opt);
  ASSERT_GE(r.plan.steps.size(), 2u);
  // A one-step plan is no longer a valid answer to this problem.
  EXPECT_FALSE(evaluatePlanCost(p, opt, {r.plan.steps.front()}));
  p.min_steps = 5;
  EXPECT_THROW(planFootsteps(p, opt), Error);
  p.min_steps = 0;
  EXPECT_THROW(planFootsteps(p, opt), Error);
}

TEST(Planner, StanceDeepInsideALargeRegionCanStep) {
  // Both feet 0.8 m from every edge of one 3 x 2 m floor region, either foot first: the first
  // step's region is the one under the feet (this once failed as "no region within one step").
  RegionSet floor;
  floor.regions.push_back(block(0, 1.5, 0.0, 0.0, 3.0, 2.0));
  for (const Side first : {Side::Left, Side::Right}) {
    FootstepProblem p = stance(floor, Eigen::Vector3d(3.5, 0.0, 0.0), 4);
    p.start_left = foot(Side::Left, 1.2, 0.2);
    p.start_right = foot(Side::Right, 0.9, 0.0, 0.0, -0.12);
    p.first_side = first;
    const PlanOptions o = testOptions();
    const PlanResult r = planFootsteps(p, o);
    expectValid(p, r, o);
  }
}

TEST(Planner, StartOutsideEveryRegion) {
  RegionSet set;
  set.regions.push_back(block(0, 0.3, 0.0, 0.0, 0.4, 0.6));
  const PlanOptions opt = testOptions();
  FootstepProblem p = stance(set, Eigen::Vector3d(0.5, 0.0, 0.0), 4);
  // The current feet are off every region but the block is within reach: plan with a warning.
  PlanResult r = planFootsteps(p, opt);
  expectValid(p, r, opt);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings.front().find("outside every region"), std::string::npos);
  // Far from every region: a clear infeasible status naming the stance foot.
  p.start_left.position.x() = -3.0;
  p.start_right.position.x() = -3.0;
  r = planFootsteps(p, opt);
  EXPECT_EQ(r.status, PlanStatus::Infeasible);
  EXPECT_NE(r.reason.find("no region is within one step"), std::string::npos) << r.reason;
  EXPECT_TRUE(r.plan.steps.empty());
}

TEST(Planner, UnreachableGoalAndTimeLimitsGiveStatusesNotHangs) {
  // Regions beyond a gap that no step crosses: only the start pad is usable.
  RegionSet set;
  set.regions.push_back(block(0, 0.0, 0.0, 0.0, 0.45, 0.6));
  set.regions.push_back(block(1, 1.5, 0.0, 0.0, 0.4, 0.6));
  PlanOptions opt = testOptions();
  const FootstepProblem p = stance(set, Eigen::Vector3d(1.5, 0.0, 0.0), 4);
  const PlanResult r = planFootsteps(p, opt);
  expectValid(p, r, opt);
  for (const auto& s : r.plan.steps) EXPECT_EQ(s.region_id, 0);
  // A tiny time limit on a large problem returns promptly with a status.
  const FootstepProblem big = randomBlockProblem(5, 8, 25, opt.robot);
  opt.config.time_limit_s = 0.02;
  opt.config.astar_fallback = false;
  const PlanResult t = planFootsteps(big, opt);
  EXPECT_LT(t.solve_time_ms, 1000.0);
  EXPECT_TRUE(t.status == PlanStatus::Feasible || t.status == PlanStatus::Timeout || t.status == PlanStatus::Optimal);
  if (!t.hasPlan()) {
    EXPECT_FALSE(t.reason.empty());
  }
}

TEST(Planner, BadInputIsRejectedWithClearErrors) {
  const PlanOptions opt = testOptions();
  FootstepProblem p = randomBlockProblem(3, 4, 6, opt.robot);
  FootstepProblem q = p;
  q.start_left.position.y() = std::nan("");
  EXPECT_THROW(planFootsteps(q, opt), Error);
  q = p;
  q.goal_xy_yaw.z() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(planFootsteps(q, opt), Error);
  q = p;
  q.regions.regions.clear();
  try {
    planFootsteps(q, opt);
    FAIL() << "expected an error for zero regions";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::Input);
    EXPECT_NE(std::string(e.what()).find("empty"), std::string::npos);
  }
  q = p;
  q.start_right.side = Side::Left;
  EXPECT_THROW(planFootsteps(q, opt), Error);
  q = p;
  q.max_steps = 0;
  EXPECT_THROW(planFootsteps(q, opt), Error);
}

TEST(Planner, RotationApproximationNeverExceedsTrueReach) {
  // Any second step the model accepts (its predecessor's rotation from the chord approximation,
  // shrunk circles, inscribed polygons) satisfies the robot's true step limits in the exact
  // frame of the first step.
  PlanOptions opt = testOptions();
  RegionSet set;
  set.regions.push_back(block(0, 0.0, 0.0, 0.0, 6.0, 6.0));
  const FootstepProblem p = stance(set, Eigen::Vector3d(1.0, 0.0, 0.0), 2);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  const double xc = 0.5 * (opt.robot.step.forward_max_m - opt.robot.step.backward_max_m);
  int accepted = 0, rejected = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::vector<Footstep> steps(2);
    steps[0] = foot(Side::Left, 0.1 * u(rng), 0.26 + 0.05 * u(rng), 0.0, 0.19 + 0.19 * u(rng));
    steps[1] = foot(Side::Right, 0, 0, 0, steps[0].yaw_rad);
    steps[0].region_id = steps[1].region_id = 0;
    const double yaw = steps[0].yaw_rad;
    const Eigen::Vector2d local(xc + 0.32 * u(rng), -(0.28 + 0.12 * u(rng)));
    steps[1].position.head<2>() = steps[0].position.head<2>() + Eigen::Rotation2Dd(yaw) * local;
    if (!evaluatePlanCost(p, opt, steps)) {
      ++rejected;
      continue;
    }
    ++accepted;
    const PlanValidation v = validatePlan(p, steps, opt.robot, nullptr, 1e-9);
    EXPECT_TRUE(v.valid) << v.reasons.front();
  }
  EXPECT_GT(accepted, 50);
  EXPECT_GT(rejected, 50);
}

TEST(Planner, RegionPruningKeepsEveryStepTheModelAccepts) {
  // Two small regions that just fit a foot (2 mm of play, 1 cm of yaw) around random steps the
  // model accepts, the second anywhere in the reach of the first: the planner prunes region
  // pairs by a superset of the rotated reachability lens, so it must still find a plan at most
  // as expensive as those steps.
  PlanOptions opt = testOptions();
  const FootConfig foot_cfg{};
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  const double xc = 0.5 * (opt.robot.step.forward_max_m - opt.robot.step.backward_max_m);
  auto tight = [&](int id, const Footstep& s) {
    const double ex = 0.5 * foot_cfg.contact_length_m + 0.02, ey = 0.5 * foot_cfg.contact_width_m + 0.04;
    SafeRegion r = blockRegion(id, s.position.x(), s.position.y(), 0.0, 2 * ex, 2 * ey, 0, 0, s.yaw_rad - 0.005, s.yaw_rad + 0.005,
                               foot_cfg);
    // Keep only 2 mm of play around the foot centre.
    r.b << s.position.x() + 0.002, -(s.position.x() - 0.002), s.position.y() + 0.002, -(s.position.y() - 0.002),
        s.yaw_rad + 0.005, -(s.yaw_rad - 0.005);
    return r;
  };
  int tried = 0;
  for (int trial = 0; trial < 400 && tried < 60; ++trial) {
    std::vector<Footstep> steps(2);
    steps[0] = foot(Side::Left, 0.3 * u(rng), 0.26 + 0.1 * u(rng), 0.0, 0.19 + 0.19 * u(rng));
    const double yaw1 = steps[0].yaw_rad - 0.2 - 0.19 * u(rng);
    steps[1] = foot(Side::Right, 0, 0, 0, yaw1);
    steps[1].position.head<2>() =
        steps[0].position.head<2>() + Eigen::Rotation2Dd(steps[0].yaw_rad) * Eigen::Vector2d(xc + 0.3 * u(rng), -(0.28 + 0.11 * u(rng)));
    RegionSet set;
    set.regions.push_back(tight(0, steps[0]));
    set.regions.push_back(tight(1, steps[1]));
    steps[0].region_id = 0;
    steps[1].region_id = 1;
    FootstepProblem p = stance(set, Eigen::Vector3d(0, 0, 0), 2);
    p.start_right = foot(Side::Right, 0.0, 0.0);
    p.start_left = foot(Side::Left, 0.0, 0.26);
    p.first_side = Side::Left;
    const Eigen::Vector2d mid = 0.5 * (steps[0].position.head<2>() + steps[1].position.head<2>());
    p.goal_xy_yaw = Eigen::Vector3d(mid.x(), mid.y(), 0.5 * (steps[0].yaw_rad + yaw1));
    const auto cost = evaluatePlanCost(p, opt, steps);
    if (!cost) continue;
    ++tried;
    const PlanResult r = planFootsteps(p, opt);
    ASSERT_EQ(r.status, PlanStatus::Optimal) << "trial " << trial << ": " << r.reason;
    EXPECT_LE(r.objective, *cost * (1 + 1e-4) + 1e-6) << "trial " << trial;
  }
  EXPECT_GE(tried, 30);
}

TEST(Planner, WarmStartFromShiftedPlanKeepsTheOptimum) {
  PlanOptions opt = testOptions();
  FootstepProblem p = randomBlockProblem(4, 5, 12, opt.robot);
  const PlanResult first = planFootsteps(p, opt);
  ASSERT_TRUE(first.hasPlan());
  const Footstep taken = first.plan.steps.front();
  (taken.side == Side::Left ? p.start_left : p.start_right) = taken;
  p.first_side = opposite(taken.side);
  const PlanResult cold = planFootsteps(p, opt);
  opt.warm_start = &first.plan;
  const PlanResult warm = planFootsteps(p, opt);
  expectValid(p, warm, opt);
  ASSERT_EQ(cold.status, PlanStatus::Optimal);
  ASSERT_EQ(warm.status, PlanStatus::Optimal);
  EXPECT_NEAR(warm.objective, cold.objective, 1e-4 * std::max(1.0, cold.objective));
}

TEST(Planner, OracleBackendsReturnValidPlans) {
  PlanOptions opt = testOptions();
  const FootstepProblem p = randomBlockProblem(1, 3, 4, opt.robot);
  const PlanResult native = planFootsteps(p, opt);
  ASSERT_EQ(native.status, PlanStatus::Optimal);
  opt.config.astar_fallback = false;
  for (const char* solver : {"bonmin", "cbc", "astar"}) {
    opt.config.solver = solver;
    const PlanResult r = planFootsteps(p, opt);
    expectValid(p, r, opt);
    // Nobody beats the certified optimum.
    EXPECT_GE(r.objective, native.objective * (1 - 1e-4)) << solver;
    if (std::string(solver) == "bonmin" && r.status == PlanStatus::Optimal) {
      EXPECT_NEAR(r.objective, native.objective, 1e-4 * native.objective);
    }
  }
}

TEST(Planner, ValidationNamesViolations) {
  const PlanOptions opt = testOptions();
  const FootstepProblem p = randomBlockProblem(2, 3, 5, opt.robot);
  const PlanResult r = planFootsteps(p, opt);
  ASSERT_TRUE(r.hasPlan());
  auto steps = r.plan.steps;
  steps[0].position.x() += 1.0;  // too far and off its region
  PlanValidation v = validatePlan(p, steps, opt.robot);
  EXPECT_FALSE(v.valid);
  bool region = false, forward = false;
  for (const auto& s : v.reasons) {
    region = region || s.find("outside region") != std::string::npos;
    forward = forward || s.find("forward") != std::string::npos;
  }
  EXPECT_TRUE(region && forward);
  steps = r.plan.steps;
  steps[0].position.z() += 0.05;
  v = validatePlan(p, steps, opt.robot);
  EXPECT_FALSE(v.valid);
  EXPECT_NE(v.reasons.front().find("off the plane"), std::string::npos);
  // Swing path against a heightmap: a wall between the feet.
  Heightmap map = Heightmap::allocate(GridGeometry::covering(-1, 3, -1, 1, 0.02));
  map.height.setConstant(0.0f);
  for (int rr = 0; rr < map.geometry.rows; ++rr)
    for (int c = 0; c < map.geometry.cols; ++c) {
      const auto q = map.geometry.cellCenter(rr, c);
      if (std::abs(q.x() - 0.5 * r.plan.steps[0].position.x()) < 0.02) map.height(rr, c) = 1.0f;
    }
  v = validatePlan(p, r.plan.steps, opt.robot, &map);
  EXPECT_FALSE(v.valid);
  EXPECT_TRUE(validatePlan(p, r.plan.steps, opt.robot).valid);
}

TEST(PlanJson, RoundTripAndErrors) {
  const PlanOptions opt = testOptions();
  const FootstepProblem p = randomBlockProblem(2, 3, 5, opt.robot);
  const PlanResult r = planFootsteps(p, opt);
  const Json j = io::planToJson(r.plan, Json{{"status", "optimal"}});
  const FootstepPlan back = io::planFromJson(j);
  ASSERT_EQ(back.steps.size(), r.plan.steps.size());
  for (std::size_t i = 0; i < back.steps.size(); ++i) {
    EXPECT_EQ(back.steps[i].side, r.plan.steps[i].side);
    EXPECT_TRUE(back.steps[i].position.isApprox(r.plan.steps[i].position, 1e-12));
    EXPECT_EQ(back.steps[i].region_id, r.plan.steps[i].region_id);
  }
  Json bad = j;
  bad["steps"][0]["position"] = {1.0, "x", 0.0};
  EXPECT_THROW(io::planFromJson(bad), Error);
  bad = j;
  bad["format"] = "other";
  EXPECT_THROW(io::planFromJson(bad), Error);
}

TEST(PlanCli, PlansAndRejectsBadInput) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("footfall-plan-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const PlanOptions opt = testOptions();
  const FootstepProblem p = randomBlockProblem(2, 4, 6, opt.robot);
  io::writeRegions(dir / "regions.json", p.regions);
  const std::string feet = " --start-left 0,0.13,0,0 --start-right 0,-0.13,0,0 ";
  const std::string base = "plan --regions " + (dir / "regions.json").string() + feet;
  auto r = test::runCli(base + fmt::format("--goal {},{},{} --max-steps 4 --time-limit-ms 20000 --out {}", p.goal_xy_yaw.x(),
                                           p.goal_xy_yaw.y(), p.goal_xy_yaw.z(), (dir / "plan.json").string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("optimal plan"), std::string::npos) << r.out;
  const FootstepPlan plan = io::readPlan(dir / "plan.json");
  EXPECT_FALSE(plan.steps.empty());
  EXPECT_TRUE(plan.optimal);
  // NaN coordinate, malformed regions, refusing to overwrite the input.
  r = test::runCli(base + "--goal 1,nan,0 --out " + (dir / "p2.json").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--goal"), std::string::npos) << r.err;
  { std::ofstream(dir / "broken.json") << "{\"format\": \"footfall-regions\", \"version\": 1, \"regions\": [{\"id\": 0"; }
  r = test::runCli("plan --regions " + (dir / "broken.json").string() + feet + "--goal 1,0,0 --out " + (dir / "p3.json").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(test::countLines(r.err), 1) << r.err;
  r = test::runCli(base + "--goal 1,0,0 --out " + (dir / "regions.json").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("refusing"), std::string::npos);
  // More steps at least than at most.
  r = test::runCli(base + "--goal 1,0,0 --max-steps 3 --min-steps 4 --out " + (dir / "p4.json").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("min_steps"), std::string::npos) << r.err;
  EXPECT_EQ(test::countLines(r.err), 1) << r.err;
  EXPECT_FALSE(fs::exists(dir / "p4.json"));
  fs::remove_all(dir);
}
