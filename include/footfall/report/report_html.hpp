#pragma once
// report.html: one self-contained page (works offline from file://) with the interactive 3D
// view of a run (viewer/, bundled at build time), the stats panel and the figures. Scene data
// is inline as base64 typed arrays (docs/formats.md "report.html").

#include <filesystem>
#include <string>
#include <vector>

#include "footfall/io/run_record.hpp"
#include "footfall/report/figures.hpp"

namespace footfall::report {

struct ReportOptions {
  /// Heightmaps with more cells are decimated (block subsampling) to at most this many, which
  /// keeps the page small and quick to open whatever the map resolution.
  int max_cells = 250000;
  bool embed_figures = true;  ///< figures inline as PNG data URIs below the 3D view
  std::string title;          ///< default: "footfall run: <course>"
};

/// True when the 3D viewer bundle was built into this binary (npm was present at build time).
bool viewerAvailable();

/// The scene data the viewer reads (the JSON inside <script id="footfall-data">).
Json sceneJson(const io::RunRecord& record, const std::vector<Figure>& figures, const ReportOptions& options = {});

/// The whole page.
std::string reportHtml(const io::RunRecord& record, const std::vector<Figure>& figures, const ReportOptions& options = {});

/// Renders the figures and writes report.html to `path` (atomically).
void writeReportHtml(const io::RunRecord& record, const std::filesystem::path& path, const ReportOptions& options = {});

/// What `footfall walk` / `footfall report` produce in a run folder: `dir`/figures/*.png,
/// `dir`/figures/figures.json and `dir`/report.html, rendering the figures once.
void writeReport(const io::RunRecord& record, const std::filesystem::path& dir, const ReportOptions& options = {},
                 const FigureOptions& figure_options = {});

}  // namespace footfall::report
