// Error types shared by every module.
//
// InputError is thrown for anything a user can get wrong (files, options, configs). Its message
// always names the source (file, option or field), where in it (line or key) and what was
// expected, so the CLI can print it verbatim and exit non-zero. Internal invariants use
// UMBRA_CHECK, which aborts loudly instead: those are bugs, not user errors.
#pragma once

#include <stdexcept>
#include <string>

namespace umbra {

class InputError : public std::runtime_error {
 public:
  // `source` is a file path or option name; `where` is "line 12", "key camera_matrix", or empty.
  InputError(const std::string& source, const std::string& where, const std::string& what);

  const std::string& source() const { return source_; }
  const std::string& where() const { return where_; }

 private:
  std::string source_;
  std::string where_;
};

[[noreturn]] void CheckFailed(const char* expr, const char* file, int line, const std::string& msg);

}  // namespace umbra

// Fails loudly (message + abort) when an internal invariant does not hold; active in all builds.
#define UMBRA_CHECK(cond, msg)                                           \
  do {                                                                   \
    if (!(cond)) ::umbra::CheckFailed(#cond, __FILE__, __LINE__, (msg)); \
  } while (0)
