#pragma once
// The effective configuration of a footfall run: one section per module. Built from defaults,
// then each --config file in order, then each --set override.

#include <filesystem>
#include <string>
#include <vector>

#include "footfall/autonomy/config.hpp"
#include "footfall/core/robot.hpp"
#include "footfall/fusion/config.hpp"
#include "footfall/planning/config.hpp"
#include "footfall/sim/config.hpp"
#include "footfall/stereo/config.hpp"
#include "footfall/terrain/config.hpp"

namespace footfall {

struct Config {
  RobotConfig robot;
  sim::SimConfig sim;
  stereo::StereoConfig stereo;
  fusion::FusionConfig fusion;
  terrain::TerrainConfig terrain;
  planning::PlanningConfig planning;
  autonomy::AutonomyConfig autonomy;

  void visitFields(ConfigVisitor& v);
  /// Checks every section; throws Error(Config) naming the offending key.
  void validate() const;
};

struct ConfigSources {
  std::string robot;                        ///< robot preset name ("atlas") or YAML path; empty = built-in defaults
  std::vector<std::filesystem::path> files; ///< applied in order
  std::vector<std::string> overrides;       ///< "section.key=value", applied last
};

/// Folder holding configs/ (robot/, courses/): $FOOTFALL_CONFIG_DIR if set, else the source
/// tree's configs/ (development), else the installed share/footfall/configs.
std::filesystem::path configDirectory();

/// Resolves a robot preset name to configs/robot/<name>.yaml; a path is returned as is.
/// Throws Error(Input) listing the available presets when the name is unknown.
std::filesystem::path resolveRobotConfig(const std::string& name_or_path);

Config loadConfig(const ConfigSources& sources);

/// configs/walk/realtime.yaml, the settings `footfall walk --realtime` starts from.
std::filesystem::path realtimeWalkPreset();
/// `sources` for a wall-clock walk: the realtime preset inserted after the robot and before the
/// user's files and overrides (so both still win).
ConfigSources realtimeWalkSources(ConfigSources sources);

}  // namespace footfall
