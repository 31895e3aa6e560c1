// Full-model weight evaluations per second (thesis Table 4.1): many particles, each a different
// pose (every part moves, so no cached part can be reused), rendered into 3 cameras and compared
// with the observed silhouettes, in parallel with oneTBB as the estimators run them.
#include <benchmark/benchmark.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <random>

#include "umbra/observe/silhouette_error.h"

namespace umbra::observe {
namespace {

camera::Rig Rig(int width, int height) {
  std::vector<camera::Camera> cams;
  for (int i = 0; i < 3; ++i) {
    const double a = 0.4 + 2.1 * i;
    cams.push_back(camera::Camera::LookAt("cam" + std::to_string(i), width, height, 1.1 * width,
                                          {4000 * std::cos(a), 4000 * std::sin(a), 1000},
                                          {0, 0, 900}, {0, 0, 1}));
  }
  return camera::Rig(cams);
}

// `level` 0 is the full detail, 1 and 2 the coarse levels (half and quarter resolution) of the
// same observation (SilhouetteError's levels of detail).
void Evaluations(benchmark::State& state, int level) {
  const int width = static_cast<int>(state.range(0)), height = static_cast<int>(state.range(1));
  const int threads = static_cast<int>(state.range(2));
  tbb::global_control control(tbb::global_control::max_allowed_parallelism, threads);
  const body::BodyModel model;
  const body::ParameterSet& set = body::ParameterSet::Tracking();
  const camera::Rig rig = Rig(width, height);
  SilhouetteError error(model, set, rig, SilhouetteError::kDefaultDetailTolerancePx, level + 1);
  Eigen::VectorXd truth = set.NullPose({0, 0, 1000});
  truth[set.Find("USL.rn")] = 0.5;
  truth[set.Find("OAR.rn")] = 1.0;
  std::vector<image::Mask> masks;
  for (size_t c = 0; c < rig.size(); ++c)
    masks.push_back(image::Mask::FromSpans(error.Render(truth, static_cast<int>(c))));
  error.SetFrame(masks);
  // 1000 particles around the truth, as after one diffusion step of the motion model.
  const Eigen::VectorXd sigma = set.InterFrameSigma(25.0);
  std::mt19937 rng(1);
  std::normal_distribution<double> normal;
  std::vector<Eigen::VectorXd> particles;
  for (int i = 0; i < 1000; ++i) {
    Eigen::VectorXd p = truth;
    for (int k = 0; k < p.size(); ++k) p[k] += sigma[k] * normal(rng);
    set.Clamp(p);
    particles.push_back(p);
  }
  std::vector<double> errors(particles.size());
  tbb::enumerable_thread_specific<std::unique_ptr<umbra::Evaluator::Scratch>> scratch([&] {
    auto s = error.NewScratch();
    s->level = level;
    return s;
  });
  for (auto _ : state) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, particles.size(), 16),
                      [&](const tbb::blocked_range<size_t>& r) {
                        auto& s = *scratch.local();
                        for (size_t i = r.begin(); i < r.end(); ++i)
                          errors[i] = error.Error(particles[i], body::PartMask().set(), s);
                      });
    benchmark::DoNotOptimize(errors.data());
  }
  state.counters["evaluations_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * particles.size()), benchmark::Counter::kIsRate);
}

void BM_FullModelEvaluations(benchmark::State& state) { Evaluations(state, 0); }
BENCHMARK(BM_FullModelEvaluations)
    ->Args({384, 288, 1})
    ->Args({384, 288, 2})
    ->Args({640, 480, 2})
    ->Args({1920, 1080, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The coarse levels of BM_FullModelEvaluations's setup (coarse-to-fine evaluation): the third
// argument is the threads, the fourth the level.
void BM_CoarseModelEvaluations(benchmark::State& state) {
  Evaluations(state, static_cast<int>(state.range(3)));
}
BENCHMARK(BM_CoarseModelEvaluations)
    ->Args({384, 288, 1, 1})
    ->Args({384, 288, 2, 1})
    ->Args({384, 288, 1, 2})
    ->Args({384, 288, 2, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace umbra::observe
