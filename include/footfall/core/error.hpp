#pragma once
// Typed errors. Library code throws footfall::Error; only apps/ turns them into messages
// and exit codes (DESIGN.md §2).

#include <stdexcept>
#include <string>
#include <string_view>

#include <fmt/format.h>

namespace footfall {

enum class ErrorCategory {
  Input,     ///< bad data given by the user (wrong sizes, NaN where not allowed, missing file)
  Config,    ///< malformed or inconsistent configuration
  Io,        ///< reading or writing failed
  Numeric,   ///< a computation could not produce a meaningful result
  Internal,  ///< a broken invariant: a bug in footfall
};

std::string_view toString(ErrorCategory category);

class Error : public std::runtime_error {
 public:
  Error(ErrorCategory category, const std::string& message)
      : std::runtime_error(message), category_(category) {}
  ErrorCategory category() const { return category_; }

 private:
  ErrorCategory category_;
};

/// Throws a footfall::Error with a fmt-formatted message.
template <class... Args>
[[noreturn]] void fail(ErrorCategory category, fmt::format_string<Args...> format, Args&&... args) {
  throw Error(category, fmt::format(format, std::forward<Args>(args)...));
}

/// Process exit code for an error of this category: 2 for what the user can fix in their
/// command line, config or input; 1 for runtime failures.
int exitCodeFor(ErrorCategory category);

}  // namespace footfall
