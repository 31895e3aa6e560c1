// Short clean simulated recordings for tests that need a capture folder.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

namespace umbra::testing {

// Simulates `frames` frames of the builtin walk-circle on the thesis-low3 rig (clean
// silhouettes, no background clip) into ScratchDir(name) and returns that folder.
std::filesystem::path CleanWalkRecording(const std::string& name, int frames, std::uint64_t seed);

// The same with realistic colour images (a random subject, JPEG frames) and a background clip of
// `background_frames` frames, for the tests of the segmentation against the true silhouettes.
std::filesystem::path RealisticWalkRecording(const std::string& name, int frames,
                                             std::uint64_t seed, int background_frames = 30);

}  // namespace umbra::testing
