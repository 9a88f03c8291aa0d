#pragma once
// Logging goes to stderr through one spdlog logger; stdout is reserved for command output.

#include <spdlog/spdlog.h>

namespace footfall {

enum class Verbosity { Quiet, Normal, Verbose, Trace };

/// Sets up the stderr logger (idempotent). Quiet shows warnings and errors only; Normal adds
/// info; Verbose adds debug; Trace everything.
void initLogging(Verbosity verbosity);

/// The project logger (created with Normal verbosity on first use).
spdlog::logger& log();

}  // namespace footfall
