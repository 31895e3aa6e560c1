#include "umbra/util/error.h"

#include <cstdio>
#include <cstdlib>

namespace umbra {
namespace {
std::string Compose(const std::string& source, const std::string& where, const std::string& what) {
  std::string msg = source;
  if (!where.empty()) msg += ", " + where;
  msg += ": " + what;
  return msg;
}
}  // namespace

InputError::InputError(const std::string& source, const std::string& where, const std::string& what)
    : std::runtime_error(Compose(source, where, what)), source_(source), where_(where) {}

void CheckFailed(const char* expr, const char* file, int line, const std::string& msg) {
  std::fprintf(stderr, "umbra internal check failed: %s (%s:%d): %s\n", expr, file, line,
               msg.c_str());
  std::abort();
}

}  // namespace umbra
