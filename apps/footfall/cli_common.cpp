#include "cli.hpp"

namespace footfall::cli {

void addConfigOptions(CLI::App& command, ConfigSources& sources) {
  command.add_option("--robot", sources.robot, "robot preset (configs/robot/<name>.yaml) or YAML path")
      ->default_str("atlas");
  command.add_option("--config", sources.files, "YAML config file(s), applied in order after the robot")
      ->type_name("FILE");
  command.add_option("--set", sources.overrides, "override one value, e.g. --set fusion.voxel_size_m=0.005")
      ->type_name("KEY=VALUE");
}

}  // namespace footfall::cli
