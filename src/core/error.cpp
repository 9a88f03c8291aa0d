#include "footfall/core/error.hpp"

namespace footfall {

std::string_view toString(ErrorCategory category) {
  switch (category) {
    case ErrorCategory::Input: return "input";
    case ErrorCategory::Config: return "config";
    case ErrorCategory::Io: return "io";
    case ErrorCategory::Numeric: return "numeric";
    case ErrorCategory::Internal: return "internal";
  }
  return "internal";
}

int exitCodeFor(ErrorCategory category) {
  switch (category) {
    case ErrorCategory::Input:
    case ErrorCategory::Config: return 2;
    case ErrorCategory::Io:
    case ErrorCategory::Numeric:
    case ErrorCategory::Internal: return 1;
  }
  return 1;
}

}  // namespace footfall
