#include "footfall/footfall_config.hpp"

#include <algorithm>
#include <cstdlib>

#include <fmt/ranges.h>

#include "footfall/core/error.hpp"

#ifndef FOOTFALL_SOURCE_CONFIG_DIR
#define FOOTFALL_SOURCE_CONFIG_DIR ""
#endif
#ifndef FOOTFALL_INSTALL_CONFIG_DIR
#define FOOTFALL_INSTALL_CONFIG_DIR ""
#endif

namespace footfall {

void Config::visitFields(ConfigVisitor& v) {
  v.section("robot", robot, "robot geometry, step limits and gait");
  v.section("sim", sim, "simulator");
  v.section("stereo", stereo, "stereo matching");
  v.section("fusion", fusion, "volumetric fusion");
  v.section("terrain", terrain, "terrain segmentation");
  v.section("planning", planning, "footstep planning");
  v.section("autonomy", autonomy, "continuous walking loop");
}

void Config::validate() const {
  robot.validate();
  sim.validate();
  stereo.validate();
  fusion.validate();
  terrain.validate();
  planning.validate();
  autonomy.validate();
}

std::filesystem::path configDirectory() {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (const char* env = std::getenv("FOOTFALL_CONFIG_DIR"); env && *env) {
    if (!fs::is_directory(env, ec)) fail(ErrorCategory::Input, "FOOTFALL_CONFIG_DIR='{}' is not a folder", env);
    return env;
  }
  for (const char* dir : {FOOTFALL_SOURCE_CONFIG_DIR, FOOTFALL_INSTALL_CONFIG_DIR})
    if (*dir && fs::is_directory(dir, ec)) return dir;
  fail(ErrorCategory::Io, "cannot find the footfall configs folder; set FOOTFALL_CONFIG_DIR");
}

std::filesystem::path resolveRobotConfig(const std::string& name_or_path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (name_or_path.find('/') != std::string::npos || name_or_path.ends_with(".yaml")) return name_or_path;
  const fs::path dir = configDirectory() / "robot";
  const fs::path file = dir / (name_or_path + ".yaml");
  if (fs::is_regular_file(file, ec)) return file;
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.path().extension() == ".yaml") names.push_back(entry.path().stem().string());
  std::sort(names.begin(), names.end());
  fail(ErrorCategory::Input, "unknown robot '{}' (available: {})", name_or_path, fmt::join(names, ", "));
}

std::filesystem::path realtimeWalkPreset() { return configDirectory() / "walk" / "realtime.yaml"; }

ConfigSources realtimeWalkSources(ConfigSources sources) {
  sources.files.insert(sources.files.begin(), realtimeWalkPreset());
  return sources;
}

Config loadConfig(const ConfigSources& sources) {
  Config config;
  if (!sources.robot.empty()) readConfigFile(resolveRobotConfig(sources.robot), config);
  for (const auto& file : sources.files) readConfigFile(file, config);
  for (const auto& assignment : sources.overrides) applyConfigOverride(assignment, config);
  config.validate();
  return config;
}

}  // namespace footfall
