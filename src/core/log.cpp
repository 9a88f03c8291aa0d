#include "footfall/core/log.hpp"

#include <mutex>

#include <spdlog/sinks/stdout_color_sinks.h>

namespace footfall {
namespace {

std::shared_ptr<spdlog::logger> makeLogger() {
  auto logger = spdlog::get("footfall");
  if (!logger) {
    logger = spdlog::stderr_color_mt("footfall");
    logger->set_pattern("%^[%L]%$ %v");
    logger->set_level(spdlog::level::info);
  }
  return logger;
}

std::shared_ptr<spdlog::logger>& instance() {
  static std::shared_ptr<spdlog::logger> logger = makeLogger();
  return logger;
}

}  // namespace

void initLogging(Verbosity verbosity) {
  spdlog::level::level_enum level = spdlog::level::info;
  switch (verbosity) {
    case Verbosity::Quiet: level = spdlog::level::warn; break;
    case Verbosity::Normal: level = spdlog::level::info; break;
    case Verbosity::Verbose: level = spdlog::level::debug; break;
    case Verbosity::Trace: level = spdlog::level::trace; break;
  }
  instance()->set_level(level);
}

spdlog::logger& log() { return *instance(); }

}  // namespace footfall
