#include "umbra/util/toml_file.h"

#include "umbra/util/error.h"

namespace umbra {
namespace {
InputError SyntaxError(const std::string& source, const toml::parse_error& e) {
  return InputError(source, "line " + std::to_string(e.source().begin.line),
                    "not valid TOML: " + std::string(e.description()));
}
}  // namespace

toml::table ParseTomlFile(const std::string& path) {
  try {
    return toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw SyntaxError(path, e);
  }
}

toml::table ParseTomlText(std::string_view text, const std::string& source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw SyntaxError(source, e);
  }
}

}  // namespace umbra
