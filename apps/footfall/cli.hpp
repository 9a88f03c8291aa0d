#pragma once

#include <filesystem>
#include <string>
#include <vector>
// Shared plumbing of the footfall CLI. Each command file registers a subcommand whose callback
// only stores the action to run; main() runs it after parsing so that every error path goes
// through one place (exit codes: 0 ok, 1 runtime error, 2 usage/config/input error).

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "footfall/footfall_config.hpp"

namespace footfall::cli {

struct Context {
  std::function<int()> action;  ///< set by the chosen subcommand
};

/// --robot, --config (repeatable) and --set (repeatable) on a subcommand.
void addConfigOptions(CLI::App& command, ConfigSources& sources);

/// The group subcommand `name` (e.g. "bench", "eval"), created on first use, so that several
/// command files can each add their own subcommand under one group.
CLI::App& commandGroup(CLI::App& app, const std::string& name, const std::string& description);

/// The peer benchmark executable `name` built next to this binary (<build>/bench/<name>), or an
/// empty path when it was not built (its peer library was not found at configure time).
std::filesystem::path peerBenchExecutable(const std::string& name);
/// Runs a peer benchmark executable with `arguments` (each passed shell-quoted) and returns its
/// exit code; Error(Io) if it cannot be started.
int runPeerBench(const std::filesystem::path& executable, const std::vector<std::string>& arguments);

// One register function per command file (command_<name>.cpp), called in order by main().
void registerConfigCommands(CLI::App& app, Context& context);
void registerSimCommands(CLI::App& app, Context& context);
void registerStereoCommands(CLI::App& app, Context& context);
void registerReportCommands(CLI::App& app, Context& context);
void registerWalkCommands(CLI::App& app, Context& context);
void registerSegmentCommands(CLI::App& app, Context& context);
void registerPlanCommands(CLI::App& app, Context& context);
void registerFuseCommands(CLI::App& app, Context& context);

}  // namespace footfall::cli
