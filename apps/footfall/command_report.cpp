// `footfall report DIR`: regenerates report.html and figures/ from an existing run folder
// (the output of `footfall walk`, docs/formats.md "Run record").

#include <iostream>
#include <memory>

#include "cli.hpp"
#include "footfall/core/log.hpp"
#include "footfall/io/run_record.hpp"
#include "footfall/report/report_html.hpp"

namespace footfall::cli {

void registerReportCommands(CLI::App& app, Context& context) {
  struct Options {
    std::string dir;
    int max_cells = report::ReportOptions{}.max_cells;
  };
  auto options = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("report", "regenerate report.html and figures/ of a run folder");
  cmd->add_option("DIR", options->dir, "run folder (with metrics.json, heightmap.yaml, regions.json, ...)")
      ->required()
      ->type_name("DIR");
  cmd->add_option("--max-cells", options->max_cells, "decimate heightmaps in the 3D view to at most this many cells")
      ->default_val(options->max_cells)
      ->check(CLI::Range(16, 50000000));
  cmd->callback([&context, options] {
    context.action = [options] {
      const std::filesystem::path dir = options->dir;
      const io::RunRecord record = io::readRunRecord(dir);
      report::ReportOptions report_options;
      report_options.max_cells = options->max_cells;
      report::writeReport(record, dir, report_options);
      if (!report::viewerAvailable())
        log().warn("this footfall was built without npm: report.html has the figures but no 3D view");
      std::cout << (dir / "report.html").string() << "\n";
      return 0;
    };
  });
}

}  // namespace footfall::cli
