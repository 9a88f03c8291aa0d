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

CLI::App& commandGroup(CLI::App& app, const std::string& name, const std::string& description) {
  for (CLI::App* existing : app.get_subcommands({}))
    if (existing->get_name() == name) return *existing;
  CLI::App* group = app.add_subcommand(name, description);
  group->require_subcommand(1);
  return *group;
}

}  // namespace footfall::cli
