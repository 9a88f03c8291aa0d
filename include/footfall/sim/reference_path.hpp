#pragma once
// Ground-truth footstep path through a course (the path the random generator checks exists and
// that `footfall sim render --walk straight` walks), and course loading by preset name.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "footfall/core/footstep.hpp"
#include "footfall/core/robot.hpp"
#include "footfall/sim/course.hpp"
#include "footfall/sim/world.hpp"

namespace footfall::sim {

struct ReferencePathOptions {
  double lattice_m = 0.025;     ///< footstep positions are on this grid
  double max_tilt_deg = 20.0;   ///< steepest face a foot may stand on
  double margin_m = 0.01;       ///< the contact patch plus this margin must be fully supported
  int beam_width = 16;
  int max_steps = 400;
};

/// A footstep sequence (alternating sides, starting with the left foot) from the course's
/// start stance until both feet are beyond goal_x_m, every step fully supported on the ground
/// truth, within the robot's step limits. nullopt when the beam search finds none.
std::optional<std::vector<Footstep>> referenceFootstepPath(const World& world, const RobotConfig& robot,
                                                           const ReferencePathOptions& options = {});

/// configs/courses/<name>.yaml for a preset name; a path (with '/' or ending in .yaml) as is.
/// Throws Error(Input) listing the presets when the name is unknown.
std::filesystem::path resolveCoursePath(const std::string& name_or_path, const std::filesystem::path& courses_dir);

/// Loads a course by preset name or path. A generator description (random) is generated with
/// `seed` and `difficulty`; candidates are regenerated (seed-derived) until a ground-truth
/// footstep path exists for `robot`, so the result is always traversable.
Course loadCourse(const std::string& name_or_path, const std::filesystem::path& courses_dir, int seed, double difficulty,
                  const RobotConfig& robot);

/// generateRandomCourse, retried until referenceFootstepPath succeeds.
Course generateTraversableCourse(const RandomCourseParams& params, const RobotConfig& robot);

}  // namespace footfall::sim
