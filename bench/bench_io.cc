// Reading motion capture: the longest shared CMU clip (2219 frames, 132 channels).
#include <benchmark/benchmark.h>

#include <filesystem>

#include "umbra/io/bvh.h"

namespace umbra::io {
namespace {

void BM_ReadLongBvh(benchmark::State& state) {
  const std::filesystem::path path =
      std::filesystem::path(UMBRA_SHARED_DIR) / "data/mocap/cmu/14_07.bvh";
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("../shared/data/mocap/cmu/14_07.bvh is missing");
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(ReadBvh(path).FrameCount());
}
BENCHMARK(BM_ReadLongBvh)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace umbra::io
