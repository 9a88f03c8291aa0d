#include <iostream>
#include <memory>

#include "cli.hpp"
#include "footfall/core/config.hpp"

namespace footfall::cli {

void registerConfigCommands(CLI::App& app, Context& context) {
  auto* config = app.add_subcommand("config", "inspect the effective configuration");
  config->require_subcommand(1);

  auto sources = std::make_shared<ConfigSources>();
  sources->robot = "atlas";
  auto* print = config->add_subcommand("print", "print the effective configuration as YAML");
  addConfigOptions(*print, *sources);
  print->callback([&context, sources] {
    context.action = [sources] {
      const Config cfg = loadConfig(*sources);
      std::cout << configToYaml(cfg);
      return 0;
    };
  });
}

}  // namespace footfall::cli
