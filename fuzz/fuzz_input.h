// Shared pieces of the libFuzzer targets: an input written to a file (most readers take paths),
// and the rule every target checks: a reader either returns or throws umbra::InputError. Any
// other exception escapes and libFuzzer reports it as a crash, as it does for a failed
// UMBRA_CHECK, a sanitizer report or a leak.
#pragma once

#include <cerrno>  // program_invocation_short_name (glibc)
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "umbra/util/error.h"

namespace umbra::fuzz {

inline std::string_view AsText(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// The folder the inputs are written to: umbra_<target> under $UMBRA_FUZZ_SCRATCH (else the
// temporary directory), emptied when the target starts. Not named by the process id: the path
// reaches the readers' comparisons, which libFuzzer traces, so a path that changed from run to
// run would change the inputs tried. Emptied, and one per target, because readers look at files
// beside their input (a capture's calibrations and shapes): what another target or an earlier
// run left there would change what a run does. Parallel jobs (-jobs) need their own
// UMBRA_FUZZ_SCRATCH each.
inline const std::filesystem::path& ScratchDir() {
  static const std::filesystem::path dir = [] {
    const char* given = std::getenv("UMBRA_FUZZ_SCRATCH");
    const std::filesystem::path base = given != nullptr && *given != '\0'
                                           ? std::filesystem::path(given)
                                           : std::filesystem::temp_directory_path();
    auto d = base / (std::string("umbra_") + program_invocation_short_name);
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::filesystem::path WriteInput(const std::string& name, std::string_view text) {
  const std::filesystem::path path = ScratchDir() / name;
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(text.data(), text.size());
  return path;
}

// Runs `read`; an InputError is the expected refusal of bad input.
template <typename F>
void ExpectReadOrInputError(F&& read) {
  try {
    read();
  } catch (const InputError&) {
  }
}

}  // namespace umbra::fuzz
