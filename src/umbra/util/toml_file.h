// Parsing TOML (captures, calibrations, strategies) with umbra's error convention: a syntax
// error becomes an InputError naming the file and the line.
#pragma once

#include <toml++/toml.h>

#include <string>
#include <string_view>

namespace umbra {

// Parses `path`. Throws InputError(path, "line N", "not valid TOML: ...").
toml::table ParseTomlFile(const std::string& path);
// Parses text that came from `source` (a file name, or "builtin:NAME").
toml::table ParseTomlText(std::string_view text, const std::string& source);

}  // namespace umbra
