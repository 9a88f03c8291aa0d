#pragma once
// One closed-loop walk in simulation (the `footfall walk` main job): the course is built into
// a world, the humanoid walks it under the continuous walking loop with the chosen perception,
// and everything the run produced is gathered into an io::RunRecord.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "footfall/autonomy/walking_loop.hpp"
#include "footfall/footfall_config.hpp"
#include "footfall/io/run_record.hpp"
#include "footfall/sim/course.hpp"

namespace footfall::closedloop {

/// The perception modes of a simulated walk: stereo (the paper's pipeline), lidar (the head's
/// spinning laser), gt (ground-truth heights of what the camera has seen).
inline const std::vector<std::string>& perceptionModes() {
  static const std::vector<std::string> modes = {"stereo", "lidar", "gt"};
  return modes;
}

/// Throws Error(Input) naming the available modes when `mode` is not one of them.
void requirePerceptionMode(const std::string& mode);

struct SimWalkOptions {
  Config config;
  std::string perception = "stereo";        ///< stereo | lidar | gt
  std::optional<Eigen::Vector3d> goal;      ///< x, y, yaw; default: 1 m past the farthest region
  /// Progress after every executed step: steps so far and distance walked (metres).
  std::function<void(int steps, double distance_m)> on_step;
  /// When set, every replanning's segmented map window is written there as
  /// replan_NNNN.heightmap.* (humanoid frame) beside replan_NNNN.truth.heightmap.* (the ground
  /// truth on the same cells, through that moment's Eq. 1 transform): the input to study the
  /// segmentation offline. The folder must be new or empty (Error(Io) otherwise).
  std::filesystem::path maps_dir;
};

struct SimWalkOutcome {
  io::RunRecord record;
  autonomy::WalkResult walk;
};

/// The segmentation, planning and validation stages bound to the terrain and planning modules.
autonomy::LoopStages makeLoopStages(const Config& config);

/// Throws Error(Input) for an unknown perception mode or an invalid course, Error(Config) for an
/// invalid configuration.
SimWalkOutcome runSimWalk(const sim::Course& course, const SimWalkOptions& options);

/// Writes the run folder: the record's files, figures/ and report.html. The folder is written
/// next to `dir` under a temporary name and renamed into place only when complete. An existing
/// `dir` is replaced only if it is an earlier run folder (it has metrics.json); anything else is
/// refused with Error(Io).
void writeRunFolder(const std::filesystem::path& dir, const io::RunRecord& record);

}  // namespace footfall::closedloop
