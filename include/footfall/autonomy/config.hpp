#pragma once

#include "footfall/core/config.hpp"

namespace footfall::autonomy {

/// The continuous walking loop (paper Sect. II-A, Algorithm 1).
struct AutonomyConfig {
  int plan_steps = 8;                        ///< footsteps per plan in the continuous-walking demo
  double goal_beyond_farthest_region_m = 1.0;///< navigation goal distance past the farthest region
  double heading_rad = 0.0;                  ///< direction of travel (course heading) in the humanoid frame
  double region_ahead_margin_m = 0.10;       ///< a region counts as "ahead" if it reaches this far past the leading foot
  double goal_tolerance_m = 0.15;            ///< halt when the stance midpoint is this close to a user goal
  double max_sim_time_s = 600.0;             ///< give up after this much simulated time
  int max_steps = 200;                       ///< give up after this many executed steps
  int max_consecutive_failed_plans = 3;      ///< halt (stuck) after this many failed replans while standing
  double max_wait_for_map_s = 5.0;           ///< halt if standing this long without any region in view
  bool realtime = false;                     ///< run against the wall clock instead of the simulated clock

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

}  // namespace footfall::autonomy
