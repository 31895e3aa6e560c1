// The hot path (DESIGN.md): render one particle's silhouette and compare it with the observed
// foreground, per camera.
#include <benchmark/benchmark.h>

#include "umbra/image/foreground_index.h"
#include "umbra/render/silhouette.h"

namespace umbra::render {
namespace {

struct Scene {
  body::BodyModel model;
  body::PoseState state{model};
  camera::Camera camera;
  image::ForegroundIndex foreground;
  SilhouetteRenderer renderer;

  Scene(int width, int height)
      : camera(camera::Camera::LookAt("c", width, height, 1.2 * width, {3500, 1200, 1300},
                                      {0, 0, 950}, {0, 0, 1})) {
    body::PoseAngles a;
    a.root_translation = {0, 0, 1000};
    a.rotation[body::kUSL][1] = 0.6;
    a.rotation[body::kOAR][1] = 1.0;
    state.Update(a);
    // The observed foreground: the same body slightly moved.
    body::PoseState moved(model);
    a.root_translation.x() += 30;
    moved.Update(a);
    image::RowSpans spans;
    RenderScratch scratch;
    renderer.Render(camera, moved.WorldVertices(), body::PartMask().set(), scratch, &spans);
    foreground.Build(image::Mask::FromSpans(spans));
  }
};

void BM_RenderAndCompare(benchmark::State& state) {
  Scene scene(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  RenderScratch scratch;
  image::RowSpans spans;
  const auto& vertices = scene.state.WorldVertices();
  int64_t error = 0;
  for (auto _ : state) {
    scene.renderer.Render(scene.camera, vertices, body::PartMask().set(), scratch, &spans);
    error = image::XorCount(spans, scene.foreground);
    benchmark::DoNotOptimize(error);
  }
  state.counters["xor_px"] = static_cast<double>(error);
  state.counters["per_s"] = benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderAndCompare)->Args({384, 288})->Args({640, 480})->Args({1920, 1080});

}  // namespace
}  // namespace umbra::render
