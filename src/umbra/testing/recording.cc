#include "umbra/testing/recording.h"

#include "umbra/sim/studio.h"
#include "umbra/testing/shared_data.h"

namespace umbra::testing {

std::filesystem::path CleanWalkRecording(const std::string& name, int frames, std::uint64_t seed) {
  const std::filesystem::path dir = ScratchDir(name);
  sim::StudioOptions o;
  o.motion = "builtin:walk-circle";
  o.rig = "thesis-low3";
  o.frames = frames;
  o.seed = seed;
  o.realism = "clean";
  o.background_frames = 0;
  sim::Simulate(o, dir);
  return dir;
}

std::filesystem::path RealisticWalkRecording(const std::string& name, int frames,
                                             std::uint64_t seed, int background_frames) {
  const std::filesystem::path dir = ScratchDir(name);
  sim::StudioOptions o;
  o.motion = "builtin:walk-circle";
  o.rig = "thesis-low3";
  o.frames = frames;
  o.seed = seed;
  o.realism = "realistic";
  o.background_frames = background_frames;
  sim::Simulate(o, dir);
  return dir;
}

}  // namespace umbra::testing
