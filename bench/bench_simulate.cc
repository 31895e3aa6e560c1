// The capture studio (umbra/sim): frames per second of simulating a recording, single thread.
// One iteration is one frame: every camera's view rendered (static room copy, cast shadow,
// z-buffered subject, exposure with gain, vignetting, blur and noise) and encoded as
// Studio::Write stores it (JPEG q80 image, PNG labels and silhouette; in memory, no disk I/O).
// The studio's set-up (motion, rig, per-camera static render) happens once, outside the timing.
// BENCHMARK_MAIN is provided by the benchmark program; only registrations here.
#include <benchmark/benchmark.h>

#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "umbra/sim/studio.h"

namespace umbra::sim {
namespace {

void SimulateFrames(benchmark::State& state, const StudioOptions& options) {
  const Studio studio(options);
  const int cameras = static_cast<int>(studio.rig().size());
  const bool realistic = options.realism == "realistic";
  std::vector<uchar> buffer;
  int frame = 0;
  for (auto _ : state) {
    for (int c = 0; c < cameras; ++c) {
      const StudioView view = studio.Render(frame, c);
      if (realistic) {
        cv::imencode(".jpg", view.image, buffer, {cv::IMWRITE_JPEG_QUALITY, 80});
        cv::imencode(".png", view.labels, buffer, {cv::IMWRITE_PNG_COMPRESSION, 1});
      } else {
        cv::imencode(".png", view.image, buffer, {cv::IMWRITE_PNG_COMPRESSION, 1});
      }
      cv::imencode(".png", view.silhouette, buffer, {cv::IMWRITE_PNG_COMPRESSION, 1});
      benchmark::DoNotOptimize(buffer.data());
    }
    frame = (frame + 1) % studio.num_frames();
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

StudioOptions Walk(const char* rig, const char* realism) {
  StudioOptions o;
  o.motion = "builtin:walk-circle";
  o.frames = 50;
  o.rig = rig;
  o.realism = realism;
  return o;
}

// The figure: 4 cameras at 640x480, realistic.
void BM_SimulateRealistic_4x640x480(benchmark::State& state) {
  SimulateFrames(state, Walk("humaneva4", "realistic"));
}
BENCHMARK(BM_SimulateRealistic_4x640x480)->Unit(benchmark::kMillisecond)->UseRealTime();

// With every layer: table, swinging door and a second person.
void BM_SimulateRealisticLayers_4x640x480(benchmark::State& state) {
  StudioOptions o = Walk("humaneva4", "realistic");
  o.occluder = "table";
  o.dynamic = "door";
  o.second_person = true;
  SimulateFrames(state, o);
}
BENCHMARK(BM_SimulateRealisticLayers_4x640x480)->Unit(benchmark::kMillisecond)->UseRealTime();

// The thesis set-up: binary silhouettes, 3 low cameras at 384x288.
void BM_SimulateClean_3x384x288(benchmark::State& state) {
  SimulateFrames(state, Walk("thesis-low3", "clean"));
}
BENCHMARK(BM_SimulateClean_3x384x288)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace umbra::sim
