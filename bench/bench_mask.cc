// Binary region masks (umbra/image): the hot-path shape error (Eq. 4.26) of rendered spans
// against a ForegroundIndex, and full-mask XOR + COUNT for run-length rows (Mask), bit-packed
// rows (internal::BitMask) and plain cv::Mat pixels (the thesis's "IMG" column, Table 4.1), at
// 384x288, 640x480 and 1920x1080.
//
// Scene: a person-like filled ellipse H/2 tall and H/10 wide (H = image height); the observed
// foreground F is the same ellipse shifted by H/40 plus two small blobs; the rendered
// silhouette P is drawn as three overlapping convex pieces (head, torso, legs) so Normalize()
// has work to do. "noisy" masks add 2% salt noise (raw segmentation output).
// BENCHMARK_MAIN is provided by the benchmark program; only registrations here.
#include <benchmark/benchmark.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <utility>
#include <vector>

#include "umbra/image/bit_mask.h"
#include "umbra/image/foreground_index.h"
#include "umbra/image/mask.h"
#include "umbra/image/morphology.h"
#include "umbra/image/row_spans.h"

namespace umbra::image {
namespace {

// Spans of a filled axis-aligned ellipse centred at (cx, cy), rows [y0, y1) only.
void AddEllipse(RowSpans& s, double cx, double cy, double ax, double ay, int y0, int y1) {
  for (int y = y0; y < y1; ++y) {
    const double t = (y - cy) / ay;
    if (std::abs(t) > 1) continue;
    const double hw = ax * std::sqrt(1 - t * t);
    s.Add(y, static_cast<int>(std::lround(cx - hw)), static_cast<int>(std::lround(cx + hw)));
  }
}

// The rendered silhouette P: the person ellipse as three overlapping pieces.
void RenderPerson(int w, int h, double dx, RowSpans& s) {
  s.Clear();
  const double cx = w / 2.0 + dx, cy = h / 2.0, ax = h / 20.0, ay = h / 4.0;
  const int top = static_cast<int>(cy - ay), bottom = static_cast<int>(cy + ay) + 1;
  const int third = (bottom - top) / 3;
  AddEllipse(s, cx, cy, ax, ay, top, top + third + 2);
  AddEllipse(s, cx, cy, ax, ay, top + third - 2, top + 2 * third + 2);
  AddEllipse(s, cx, cy, ax, ay, top + 2 * third - 2, bottom);
  s.Normalize();
}

// Salt noise of density 2% (seeded) XOR-ed into m.
void AddNoise(cv::Mat& m, unsigned seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution salt(0.02);
  for (int y = 0; y < m.rows; ++y) {
    for (int x = 0; x < m.cols; ++x) {
      if (salt(rng)) m.at<uint8_t>(y, x) ^= 255;
    }
  }
}

cv::Mat Foreground(int w, int h, bool noisy) {
  cv::Mat m(h, w, CV_8UC1, cv::Scalar(0));
  cv::ellipse(m, cv::Point(w / 2 + h / 40, h / 2), cv::Size(h / 20, h / 4), 0, 0, 360,
              cv::Scalar(255), cv::FILLED);
  cv::circle(m, cv::Point(w / 5, h / 5), h / 30, cv::Scalar(255), cv::FILLED);
  cv::circle(m, cv::Point(4 * w / 5, 3 * h / 4), h / 25, cv::Scalar(255), cv::FILLED);
  if (noisy) AddNoise(m, 1);
  return m;
}

// F, the rendered P as spans, and P as a Mask (noisy: P with its own salt noise, so that the
// full-mask benchmarks combine two noisy masks).
struct Scene {
  Scene(int w, int h, bool noisy) : p(w, h) {
    RenderPerson(w, h, 0, p);
    f = Mask::FromMat(Foreground(w, h, noisy));
    p_mask = Mask::FromSpans(p);
    if (noisy) {
      cv::Mat m = p_mask.ToMat();
      AddNoise(m, 2);
      p_mask = Mask::FromMat(m);
    }
  }
  RowSpans p;
  Mask f, p_mask;
};

void SetLabel(benchmark::State& state, const Mask& a, const Mask& b) {
  state.counters["runs"] = static_cast<double>(a.num_runs() + b.num_runs());
}

// Hot path: COUNT(XOR(P, F)) from normalized spans, two lookups per span.
void BM_XorCountSpans(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const Scene scene(w, h, false);
  const ForegroundIndex idx(scene.f);
  if (XorCount(scene.p, idx) != CountXor(scene.p_mask, scene.f)) {
    state.SkipWithError("XorCount disagrees with CountXor");
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(XorCount(scene.p, idx));
  state.counters["spans"] = static_cast<double>(scene.p.num_spans());
}

// The same restricted to pixels outside a blocking mask (a table across the lower third).
void BM_XorCountSpansBlocked(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const Scene scene(w, h, false);
  Mask blocked(w, h);
  for (int y = 2 * h / 3; y < 3 * h / 4; ++y) blocked.Fill(y, w / 3, 2 * w / 3);
  const ForegroundIndex idx(scene.f, blocked);
  for (auto _ : state) benchmark::DoNotOptimize(XorCountUnblocked(scene.p, idx));
  state.counters["spans"] = static_cast<double>(scene.p.num_spans());
}

// Span building (Clear, 3 pieces of Add, Normalize) plus XorCount: what a particle costs
// besides projecting the body; allocation-free in steady state.
void BM_SpansBuildNormalizeXorCount(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const Scene scene(w, h, false);
  const ForegroundIndex idx(scene.f);
  RowSpans p(w, h);
  for (auto _ : state) {
    RenderPerson(w, h, 1.5, p);
    benchmark::DoNotOptimize(XorCount(p, idx));
  }
}

// Clear + Add of the same 3-piece spans (precomputed) + Normalize: the span bookkeeping alone.
void BM_SpansNormalize(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  RowSpans pieces(w, h);
  RenderPerson(w, h, 1.5, pieces);
  std::vector<std::pair<int, Span>> raw;  // the pieces' spans, overlapping where they meet
  const double cy = h / 2.0, ay = h / 4.0;
  const int top = static_cast<int>(cy - ay), third = (static_cast<int>(cy + ay) + 1 - top) / 3;
  for (int y = pieces.ymin(); y <= pieces.ymax(); ++y) {
    for (const Span& sp : pieces.Row(y)) {
      raw.push_back({y, sp});
      if (y >= top + third - 2 && y < top + third + 2) raw.push_back({y, sp});
      if (y >= top + 2 * third - 2 && y < top + 2 * third + 2) raw.push_back({y, sp});
    }
  }
  RowSpans p(w, h);
  const ForegroundIndex idx(Scene(w, h, false).f);
  for (auto _ : state) {
    p.Clear();
    for (const auto& [y, sp] : raw) p.Add(y, sp.x0, sp.x1);
    p.Normalize();
    benchmark::DoNotOptimize(XorCount(p, idx));
  }
  state.counters["added"] = static_cast<double>(raw.size());
}

// The same overlapping spans counted by their union in bit rows, without Normalize (the
// evaluator's hot path, CountShapeOfUnion).
void BM_SpansUnionCount(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  RowSpans pieces(w, h);
  RenderPerson(w, h, 1.5, pieces);
  const double cy = h / 2.0, ay = h / 4.0;
  const int top = static_cast<int>(cy - ay), third = (static_cast<int>(cy + ay) + 1 - top) / 3;
  RowSpans p(w, h);
  for (int y = pieces.ymin(); y <= pieces.ymax(); ++y) {
    for (const Span& sp : pieces.Row(y)) {
      p.Add(y, sp.x0, sp.x1);
      if (y >= top + third - 2 && y < top + third + 2) p.Add(y, sp.x0, sp.x1);
      if (y >= top + 2 * third - 2 && y < top + 2 * third + 2) p.Add(y, sp.x0, sp.x1);
    }
  }
  const ForegroundIndex idx(Scene(w, h, false).f);
  UnionScratch bits;
  RowSpans normalized = p;
  normalized.Normalize();
  if (CountShapeOfUnion(p, idx, bits).Xor() != XorCount(normalized, idx)) {
    state.SkipWithError("CountShapeOfUnion disagrees with XorCount");
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(CountShapeOfUnion(p, idx, bits));
  state.counters["added"] = static_cast<double>(p.num_spans());
}

// Once per camera and frame.
void BM_ForegroundIndexBuild(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const Scene scene(w, h, false);
  ForegroundIndex idx;
  for (auto _ : state) {
    idx.Build(scene.f);
    benchmark::DoNotOptimize(idx.count());
  }
}

// Full masks, run-length rows: XOR materialised, then COUNT (Eq. 4.23, 4.25).
void BM_MaskXorThenCount(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const Scene scene(w, h, state.range(2) != 0);
  for (auto _ : state) benchmark::DoNotOptimize(Xor(scene.p_mask, scene.f).Count());
  SetLabel(state, scene.p_mask, scene.f);
}

// Full masks, run-length rows: COUNT(XOR) by inclusion-exclusion, nothing materialised.
void BM_MaskCountXor(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const Scene scene(w, h, state.range(2) != 0);
  for (auto _ : state) benchmark::DoNotOptimize(CountXor(scene.p_mask, scene.f));
  SetLabel(state, scene.p_mask, scene.f);
}

// Full masks, bit-packed rows: XOR into a reused mask, then popcount.
void BM_BitsXorThenCount(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const Scene scene(w, h, state.range(2) != 0);
  const auto a = internal::BitMask::FromMask(scene.p_mask);
  const auto b = internal::BitMask::FromMask(scene.f);
  internal::BitMask out(w, h);
  for (auto _ : state) {
    internal::Xor(a, b, &out);
    benchmark::DoNotOptimize(out.Count());
  }
}

// Full masks, bit-packed rows: fused popcount(a ^ b).
void BM_BitsCountXor(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const Scene scene(w, h, state.range(2) != 0);
  const auto a = internal::BitMask::FromMask(scene.p_mask);
  const auto b = internal::BitMask::FromMask(scene.f);
  if (internal::CountXor(a, b) != CountXor(scene.p_mask, scene.f)) {
    state.SkipWithError("BitMask disagrees with Mask");
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(internal::CountXor(a, b));
}

// Pixel images (Table 4.1 "IMG"): cv::bitwise_xor into a reused image + cv::countNonZero.
void BM_MatXorThenCount(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const Scene scene(w, h, state.range(2) != 0);
  const cv::Mat a = scene.p_mask.ToMat(), b = scene.f.ToMat();
  cv::Mat out;
  for (auto _ : state) {
    cv::bitwise_xor(a, b, out);
    benchmark::DoNotOptimize(cv::countNonZero(out));
  }
}

// Dilate r = 2 as the library does it (run-length or, for many runs, via bit-packed rows).
void BM_MaskDilate(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const Scene scene(w, h, state.range(2) != 0);
  const auto shape = state.range(3) ? StructuringElement::kDisc : StructuringElement::kSquare;
  for (auto _ : state) benchmark::DoNotOptimize(Dilate(scene.f, 2, shape));
  SetLabel(state, scene.f, Mask());
  state.counters["bits"] = internal::PreferBits(scene.f);
}

// Open r = 2 (erode + dilate), the usual cleaning of raw segmentation output.
void BM_MaskOpen(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const Scene scene(w, h, state.range(2) != 0);
  const auto shape = state.range(3) ? StructuringElement::kDisc : StructuringElement::kSquare;
  for (auto _ : state) benchmark::DoNotOptimize(Open(scene.f, 2, shape));
}

// Run-length rows only.
void BM_RunsDilate(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const Scene scene(w, h, state.range(2) != 0);
  const auto shape = state.range(3) ? StructuringElement::kDisc : StructuringElement::kSquare;
  for (auto _ : state) benchmark::DoNotOptimize(internal::DilateRuns(scene.f, 2, shape));
}

// Bit-packed rows only (no conversion).
void BM_BitsDilate(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const Scene scene(w, h, state.range(2) != 0);
  const auto shape = state.range(3) ? StructuringElement::kDisc : StructuringElement::kSquare;
  const auto a = internal::BitMask::FromMask(scene.f);
  for (auto _ : state) benchmark::DoNotOptimize(internal::Dilate(a, 2, shape));
}

void BM_MatDilate(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const Scene scene(w, h, state.range(2) != 0);
  const cv::Mat k = cv::getStructuringElement(state.range(3) ? cv::MORPH_ELLIPSE : cv::MORPH_RECT,
                                              cv::Size(5, 5));
  const cv::Mat a = scene.f.ToMat();
  cv::Mat out;
  for (auto _ : state) cv::dilate(a, out, k);
}

void Sizes(benchmark::internal::Benchmark* b) {
  for (auto [w, h] : {std::pair{384, 288}, {640, 480}, {1920, 1080}}) b->Args({w, h});
}
// (w, h, noisy)
void SizesNoisy(benchmark::internal::Benchmark* b) {
  for (int noisy : {0, 1}) {
    for (auto [w, h] : {std::pair{384, 288}, {640, 480}, {1920, 1080}}) b->Args({w, h, noisy});
  }
}
// (w, h, noisy, disc), radius 2
void SizesDilate(benchmark::internal::Benchmark* b) {
  for (int disc : {0, 1}) {
    for (int noisy : {0, 1}) {
      for (auto [w, h] : {std::pair{384, 288}, {640, 480}, {1920, 1080}}) {
        b->Args({w, h, noisy, disc});
      }
    }
  }
}

BENCHMARK(BM_XorCountSpans)->Apply(Sizes)->ArgNames({"w", "h"});
BENCHMARK(BM_XorCountSpansBlocked)->Apply(Sizes)->ArgNames({"w", "h"});
BENCHMARK(BM_SpansBuildNormalizeXorCount)->Apply(Sizes)->ArgNames({"w", "h"});
BENCHMARK(BM_SpansNormalize)->Apply(Sizes)->ArgNames({"w", "h"});
BENCHMARK(BM_SpansUnionCount)->Apply(Sizes)->ArgNames({"w", "h"});
BENCHMARK(BM_ForegroundIndexBuild)->Apply(Sizes)->ArgNames({"w", "h"});
BENCHMARK(BM_MaskXorThenCount)->Apply(SizesNoisy)->ArgNames({"w", "h", "noisy"});
BENCHMARK(BM_MaskCountXor)->Apply(SizesNoisy)->ArgNames({"w", "h", "noisy"});
BENCHMARK(BM_BitsXorThenCount)->Apply(SizesNoisy)->ArgNames({"w", "h", "noisy"});
BENCHMARK(BM_BitsCountXor)->Apply(SizesNoisy)->ArgNames({"w", "h", "noisy"});
BENCHMARK(BM_MatXorThenCount)->Apply(SizesNoisy)->ArgNames({"w", "h", "noisy"});
BENCHMARK(BM_MaskDilate)->Apply(SizesDilate)->ArgNames({"w", "h", "noisy", "disc"});
BENCHMARK(BM_MaskOpen)->Apply(SizesDilate)->ArgNames({"w", "h", "noisy", "disc"});
BENCHMARK(BM_RunsDilate)->Apply(SizesDilate)->ArgNames({"w", "h", "noisy", "disc"});
BENCHMARK(BM_BitsDilate)->Apply(SizesDilate)->ArgNames({"w", "h", "noisy", "disc"});
BENCHMARK(BM_MatDilate)->Apply(SizesDilate)->ArgNames({"w", "h", "noisy", "disc"});

}  // namespace
}  // namespace umbra::image
