// Motion graphs (thesis 6.1): snippet construction, and the query of Alg. 6.1 line 7 (all
// vertices within eps_sn = 5 cm of the current snippet) on a graph of 100,000 vertices, through
// the spatial index and by brute force (the thesis: 13,440 vertices in 70 ms).
//
// The graph's snippets come from real CMU motion retargeted onto umbra's body (walk 07_03 and
// kick 10_02, when ../shared is present; else the builtin motions), each replayed many times
// with a different speed (0.7x-1.4x) and a different constant offset of every joint angle
// (sigma 3 deg): variations of the same activities, as a long recording holds them.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <random>

#include "umbra/io/bvh.h"
#include "umbra/io/retarget.h"
#include "umbra/learn/motion_graph.h"
#include "umbra/learn/sequence.h"
#include "umbra/sim/builtin_motion.h"

namespace umbra::learn {
namespace {

namespace fs = std::filesystem;

fs::path SharedMocap(const std::string& name) {
  const char* env = std::getenv("UMBRA_SHARED_DIR");
  return fs::path(env ? env : UMBRA_SHARED_DIR) / "data/mocap/cmu" / name;
}

std::vector<io::Motion> SourceMotions(std::string* origin) {
  std::vector<io::Motion> out;
  for (const char* clip : {"07_03.bvh", "10_02.bvh"}) {
    const fs::path p = SharedMocap(clip);
    if (!fs::exists(p)) break;
    io::RetargetOptions o;
    o.fps = 25;
    out.push_back(io::Retarget(io::ReadBvh(p), p.string(), o).motion);
  }
  if (out.size() == 2) {
    *origin = "CMU 07_03 + 10_02";
    return out;
  }
  out.clear();
  for (const auto& name : sim::BuiltinMotionNames())
    out.push_back(sim::MakeBuiltinMotion(name, body::Shape::MeanMale()));
  *origin = "builtin motions";
  return out;
}

// Variation `k` of a motion: replayed at another speed with constant joint angle offsets.
io::Motion Variation(const io::Motion& m, int k) {
  std::mt19937 rng(1000 + k);
  std::uniform_real_distribution<double> speed(0.7, 1.4);
  std::normal_distribution<double> angle(0.0, 3.0 * 3.14159265 / 180);
  LabelledMotion clip;
  clip.motion = m;
  clip.motion.fps = m.fps * speed(rng);  // the same frames played faster or slower
  io::Motion out = Resample(clip, m.fps).motion;
  Eigen::VectorXd offset = Eigen::VectorXd::Zero(m.set->size());
  for (int i = 0; i < m.set->size(); ++i)
    if (m.set->parameter(i).kind == body::Parameter::Kind::kRotation &&
        m.set->parameter(i).part != body::kBEC && m.set->parameter(i).vmax > 0)
      offset[i] = angle(rng);
  for (auto& p : out.poses) {
    p += offset;
    m.set->Clamp(p);
  }
  return out;
}

struct Fixture {
  MotionGraph graph;
  std::vector<std::vector<float>> queries;
  std::string origin;
};

// Vertices are appended without linking neighbours (linking 100,000 vertices is a separate
// cost from querying), then the index is built once, as Load() does.
const Fixture& Graph(int vertices) {
  static std::map<int, std::unique_ptr<Fixture>> cache;
  auto& f = cache[vertices];
  if (f) return *f;
  f = std::make_unique<Fixture>();
  const auto sources = SourceMotions(&f->origin);
  MotionGraph& g = f->graph;
  const JointComputer joints(g.set());
  for (int k = 0; g.size() < vertices; ++k) {
    const io::Motion m = Variation(sources[k % sources.size()], k);
    const int s = g.AddSequence({"variation " + std::to_string(k), m.fps, 0, m.num_frames()});
    MotionHistory history;
    int previous = -1, step = 0;
    for (int fr = 0; fr < m.num_frames() && g.size() < vertices; ++fr) {
      const Eigen::VectorXd pose = m.set->ConvertTo(m.poses[fr], g.set());
      if (!history.Add(joints.Compute(pose))) continue;
      ++step;
      if (!history.full()) continue;
      previous = g.AddVertex({s, fr, step}, pose, history.Snippet().data(), previous);
    }
  }
  // Queries: new variations, never added.
  for (int k = 0; k < static_cast<int>(sources.size()) * 4; ++k) {
    const io::Motion m = Variation(sources[k % sources.size()], 900000 + k);
    MotionHistory history;
    for (int fr = 0; fr < m.num_frames(); ++fr)
      if (history.Add(joints.Compute(m.set->ConvertTo(m.poses[fr], g.set()))) && history.full() &&
          fr % 7 == 0)
        f->queries.push_back(history.Snippet());
  }
  return *f;
}

void BM_GraphQuery(benchmark::State& state) {
  const Fixture& f = Graph(static_cast<int>(state.range(0)));
  size_t q = 0, found = 0, candidates = 0, queries = 0;
  for (auto _ : state) {
    const auto r = f.graph.Near(f.queries[q].data(), f.graph.settings().eps_sn_mm);
    found += r.size();
    candidates += f.graph.index().last_candidates();
    ++queries;
    q = (q + 1) % f.queries.size();
    benchmark::DoNotOptimize(r.data());
  }
  state.counters["neighbours"] = double(found) / queries;
  state.counters["exact_checks"] = double(candidates) / queries;
  state.SetLabel(f.origin);
}
BENCHMARK(BM_GraphQuery)->Arg(13440)->Arg(100000)->Unit(benchmark::kMillisecond);

void BM_GraphQueryBruteForce(benchmark::State& state) {
  const Fixture& f = Graph(static_cast<int>(state.range(0)));
  size_t q = 0;
  const float* data = f.graph.snippet(0);
  for (auto _ : state) {
    const auto r =
        f.graph.index().RadiusBruteForce(data, f.queries[q].data(), f.graph.settings().eps_sn_mm);
    q = (q + 1) % f.queries.size();
    benchmark::DoNotOptimize(r.data());
  }
  state.SetLabel(f.origin);
}
BENCHMARK(BM_GraphQueryBruteForce)->Arg(13440)->Arg(100000)->Unit(benchmark::kMillisecond);

// Joint positions of one pose on the reference body, the 2 cm test and the snippet of Eq. 6.1.
void BM_SnippetConstruction(benchmark::State& state) {
  const io::Motion m = sim::MakeBuiltinMotion("walk-circle", body::Shape::MeanMale());
  const JointComputer joints(*m.set);
  MotionHistory history;
  size_t f = 0;
  for (auto _ : state) {
    history.Add(joints.Compute(m.poses[f]));
    benchmark::DoNotOptimize(history.Snippet().data());
    f = (f + 1) % m.poses.size();
  }
}
BENCHMARK(BM_SnippetConstruction)->Unit(benchmark::kMicrosecond);

void BM_SnippetDistance(benchmark::State& state) {
  const Fixture& f = Graph(13440);
  int v = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        SnippetDistance(f.queries[0].data(), f.graph.snippet(v), f.graph.snippet_size()));
    v = (v + 1) % f.graph.size();
  }
}
BENCHMARK(BM_SnippetDistance);

}  // namespace
}  // namespace umbra::learn
