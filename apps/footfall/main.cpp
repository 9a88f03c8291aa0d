// footfall command-line tool: parses arguments, loads config, calls the library.

#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>

#include "cli.hpp"
#include "footfall/core/error.hpp"
#include "footfall/core/log.hpp"
#include "footfall/core/memory.hpp"
#include "footfall/version.hpp"

int main(int argc, char** argv) {
  using namespace footfall;
  // Per-frame and per-replan buffers are reused instead of faulted in again (core/memory.hpp).
  retainFreedHeapMemory();
  CLI::App app{"footfall: continuous legged locomotion over uneven terrain from stereo fusion", "footfall"};
  app.set_version_flag("--version", std::string("footfall ") + std::string(kVersion));
  int verbose = 0;
  bool quiet = false;
  app.add_flag("-v,--verbose", verbose, "more log output on stderr (-vv for trace)");
  app.add_flag("-q,--quiet", quiet, "only warnings and errors on stderr");
  app.fallthrough();

  cli::Context context;
  cli::registerConfigCommands(app, context);
  cli::registerSimCommands(app, context);
  cli::registerStereoCommands(app, context);
  cli::registerReportCommands(app, context);
  cli::registerWalkCommands(app, context);
  cli::registerSegmentCommands(app, context);
  cli::registerPlanCommands(app, context);
  cli::registerFuseCommands(app, context);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "footfall: " << e.what() << " (see 'footfall --help')\n";
    return 2;
  }

  initLogging(quiet ? Verbosity::Quiet : verbose >= 2 ? Verbosity::Trace : verbose == 1 ? Verbosity::Verbose : Verbosity::Normal);
  try {
    if (!context.action) {
      std::cerr << "footfall: a command is required (see 'footfall --help')\n";
      return 2;
    }
    return context.action();
  } catch (const Error& e) {
    std::cerr << "footfall: " << toString(e.category()) << " error: " << e.what() << "\n";
    return exitCodeFor(e.category());
  } catch (const std::exception& e) {
    std::cerr << "footfall: internal error: " << e.what() << "\n";
    return 1;
  }
}
