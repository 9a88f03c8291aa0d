#include "cli.hpp"

#include <sys/wait.h>

#include <cstdlib>
#include <iostream>

#include "footfall/core/error.hpp"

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

std::filesystem::path peerBenchExecutable(const std::string& name) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  const fs::path peer = self.parent_path().parent_path() / "bench" / name;
  return fs::is_regular_file(peer, ec) ? peer : fs::path{};
}

int runPeerBench(const std::filesystem::path& executable, const std::vector<std::string>& arguments) {
  auto quoted = [](const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  };
  std::string command = quoted(executable.string());
  for (const auto& a : arguments) command += " " + quoted(a);
  std::cout.flush();
  const int status = std::system(command.c_str());
  if (status == -1) fail(ErrorCategory::Io, "cannot run '{}'", executable.string());
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

}  // namespace footfall::cli
