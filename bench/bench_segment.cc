// Foreground segmentation (umbra/image/segmenter.h): frames per second per camera at 644x486
// (the real studio's size), one thread. The frames are the capture studio's realistic images of
// a walking subject (textured room, cast shadow, noise, gain drift), JPEG-compressed at q80 as
// Studio::Write stores them, 30 empty-scene frames for training; all made once, outside the
// timing. One iteration segments one frame of one camera (raw classification and the common
// clean-up), cycling through 40 frames with increasing frame numbers, as a tracking run does.
// BENCHMARK_MAIN is provided by the benchmark program; only registrations here.
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "umbra/image/codebook_model.h"
#include "umbra/image/segmenter.h"
#include "umbra/sim/studio.h"

namespace umbra::image {
namespace {

constexpr int kFrames = 40, kBackgroundFrames = 30;

struct Footage {
  std::vector<cv::Mat> background, frames;
};

cv::Mat AsStored(const cv::Mat& image) {
  std::vector<uchar> jpeg;
  cv::imencode(".jpg", image, jpeg, {cv::IMWRITE_JPEG_QUALITY, 80});
  return cv::imdecode(jpeg, cv::IMREAD_COLOR);
}

const Footage& Studio644x486() {
  static const Footage footage = [] {
    sim::StudioOptions o;
    o.motion = "builtin:walk-circle";
    o.rig = "thesis-low3";
    o.resolution = camera::ImageSize{644, 486};
    o.realism = "realistic";
    o.frames = kFrames;
    o.background_frames = kBackgroundFrames;
    const sim::Studio studio(o);
    Footage f;
    for (int i = 0; i < kBackgroundFrames; ++i)
      f.background.push_back(AsStored(studio.RenderBackground(i, 0).image));
    for (int i = 0; i < kFrames; ++i) f.frames.push_back(AsStored(studio.Render(i, 0).image));
    return f;
  }();
  return footage;
}

void Segment(benchmark::State& state, const char* method, bool update) {
  cv::setNumThreads(1);  // MOG2 and KNN split rows over threads otherwise
  const Footage& footage = Studio644x486();
  SegmenterOptions o;
  o.update = update;
  auto segmenter = MakeSegmenter(method, o);
  segmenter->Train(footage.background);
  int frame = 0;
  int64_t foreground = 0;
  for (auto _ : state) {
    const Mask m = segmenter->Segment(footage.frames[frame % kFrames], frame);
    foreground += m.Count();
    ++frame;
  }
  benchmark::DoNotOptimize(foreground);
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["fg_px"] = static_cast<double>(foreground) / std::max<int64_t>(1, frame);
  cv::setNumThreads(-1);
}

void BM_Segment_644x486(benchmark::State& state, const char* method, bool update) {
  Segment(state, method, update);
}
BENCHMARK_CAPTURE(BM_Segment_644x486, codebook, "codebook", true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Segment_644x486, codebook_no_update, "codebook", false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Segment_644x486, median, "median", false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Segment_644x486, mog2, "mog2", true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Segment_644x486, knn, "knn", true)->Unit(benchmark::kMillisecond);

// The codebook's classification alone (no clean-up), and the clean-up alone on its output.
void BM_CodebookClassify_644x486(benchmark::State& state) {
  const Footage& footage = Studio644x486();
  CodebookModel model;
  model.Train(footage.background);
  int frame = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(model.Segment(footage.frames[frame % kFrames], frame));
    ++frame;
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_CodebookClassify_644x486)->Unit(benchmark::kMillisecond);

void BM_CleanForeground_644x486(benchmark::State& state) {
  const Footage& footage = Studio644x486();
  CodebookModel model;
  model.Train(footage.background);
  std::vector<Mask> raw;
  for (int i = 0; i < kFrames; ++i) raw.push_back(model.Segment(footage.frames[i], i));
  const SegmenterOptions o;
  int frame = 0;
  for (auto _ : state) benchmark::DoNotOptimize(CleanForeground(raw[frame++ % kFrames], o));
}
BENCHMARK(BM_CleanForeground_644x486)->Unit(benchmark::kMillisecond);

// Training on the 30-frame empty-scene clip.
void BM_CodebookTrain_644x486_30(benchmark::State& state) {
  const Footage& footage = Studio644x486();
  for (auto _ : state) {
    CodebookModel model;
    model.Train(footage.background);
    benchmark::DoNotOptimize(model.NumCodewords(0, 0));
  }
}
BENCHMARK(BM_CodebookTrain_644x486_30)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace umbra::image
