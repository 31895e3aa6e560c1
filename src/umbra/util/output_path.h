// Guards against an output that would overwrite an input: a run writing into the capture it
// reads, a conversion writing over its source file, two outputs of one command on one file.
#pragma once

#include <filesystem>
#include <string>

namespace umbra {

// True when `output` names the same file or folder as `input`, or lies inside the folder
// `input`. Both are compared as weakly canonical absolute paths (symbolic links and "..", "."
// resolved as far as the paths exist), and existing files also by identity (hard links).
bool IsSameOrInside(const std::filesystem::path& output, const std::filesystem::path& input);

// Throws InputError(output_option, path, ...) when IsSameOrInside(output, input); options name
// the command-line options ("--out", "CAPTURE") for the message. Empty paths are never refused.
void CheckOutputNotInput(const std::string& output_option, const std::filesystem::path& output,
                         const std::string& input_option, const std::filesystem::path& input);

// Creates the output folder `path` (and its parents) for option `option`, or throws
// InputError(option, path, reason) when it cannot: a file in the way, no permission.
void CreateOutputFolder(const std::string& option, const std::filesystem::path& path);

}  // namespace umbra
