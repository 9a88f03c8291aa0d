// Native branch-and-bound against the Bonmin oracle (B-OA, exact for this convex MIQP) on seeded
// random block fields. Both solve the model built by the same row builder (formulation.cpp); the
// full set of sizes runs in footfall bench planner, this subset fits in about a minute.

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "footfall/planning/planner.hpp"
#include "footfall/planning/random_problems.hpp"

using namespace footfall;
using namespace footfall::planning;

namespace {

struct Case {
  std::uint64_t seed;
  int footsteps;  ///< N: planned steps + the two current feet
  int regions;
};

std::vector<Case> cases() {
  // Seed 1006 (N = 5, R = 5) is where the earlier oracle model, with one big-M for every row,
  // made Bonmin's hybrid algorithm claim an optimum 61% above native's.
  std::vector<Case> out{{1006, 5, 5}};
  for (int i = 0; i < 30; ++i) out.push_back({static_cast<std::uint64_t>(2000 + i), 4 + i % 3, 3 + (i * 5) % 6});
  return out;
}

}  // namespace

TEST(Agreement, NativeMatchesBonminOnRandomBlockFields) {
  PlanOptions native;
  native.config.time_limit_s = 20.0;
  native.config.mip_gap = 1e-5;
  PlanOptions bonmin = native;
  bonmin.config.solver = "bonmin";
  bonmin.config.astar_fallback = false;
  int compared = 0;
  double worst = 0;
  for (const Case& c : cases()) {
    const FootstepProblem p = randomBlockProblem(c.seed, c.footsteps - 2, c.regions, native.robot);
    const PlanResult a = planFootsteps(p, native);
    const PlanResult b = planFootsteps(p, bonmin);
    ASSERT_TRUE(a.hasPlan()) << "seed " << c.seed << ": " << a.reason;
    const auto va = validatePlan(p, a.plan.steps, native.robot);
    EXPECT_TRUE(va.valid) << "seed " << c.seed << ": " << (va.reasons.empty() ? "" : va.reasons.front());
    if (b.hasPlan()) {
      const auto vb = validatePlan(p, b.plan.steps, native.robot);
      EXPECT_TRUE(vb.valid) << "seed " << c.seed << ": " << (vb.reasons.empty() ? "" : vb.reasons.front());
      // Native's certified optimum is a lower bound (within its gap) for any plan Bonmin returns.
      EXPECT_GE(b.objective, a.objective - 1e-4 * std::max(1.0, std::abs(a.objective))) << "seed " << c.seed;
    }
    if (a.status != PlanStatus::Optimal || b.status != PlanStatus::Optimal) continue;
    ++compared;
    const double rel = std::abs(a.objective - b.objective) / std::max(1.0, std::abs(b.objective));
    worst = std::max(worst, rel);
    EXPECT_LE(rel, 1e-4) << "seed " << c.seed << " N=" << c.footsteps << " R=" << c.regions << ": native " << a.objective
                         << " bonmin " << b.objective;
  }
  EXPECT_GE(compared, 28) << "too few problems where both solvers certified optimality";
  RecordProperty("max_rel_objective_diff", std::to_string(worst));
}
