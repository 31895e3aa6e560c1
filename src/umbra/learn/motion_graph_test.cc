// Spatio-temporal neighbourhood graphs (6.1.1): successor edges along each sequence, common
// temporal neighbours between repetitions of a motion (Eq. 6.6-6.10), file round trip.
#include "umbra/learn/motion_graph.h"

#include <gtest/gtest.h>

#include <cstring>
#include <map>

#include "umbra/sim/builtin_motion.h"
#include "umbra/testing/shared_data.h"

namespace umbra::learn {
namespace {

io::Motion Walk() { return sim::MakeBuiltinMotion("walk-circle", body::Shape::MeanMale()); }

// The motion twice in a row (the builtin walk is periodic: the second circle continues the
// first seamlessly).
io::Motion Twice(const io::Motion& m) {
  io::Motion out = m;
  out.poses.insert(out.poses.end(), m.poses.begin(), m.poses.end());
  return out;
}

TEST(MotionGraph, SuccessorEdgesFollowTheSequence) {
  MotionGraph g;
  const GrowResult r = AddMotion(g, Walk(), "walk");
  ASSERT_GT(r.vertices, 50);
  EXPECT_EQ(g.size(), r.vertices);
  EXPECT_EQ(g.num_successor_edges(), r.vertices - 1);
  for (int v = 0; v + 1 < g.size(); ++v) {
    ASSERT_EQ(g.successors(v).size(), 1u);
    EXPECT_EQ(g.successors(v)[0], v + 1);
    EXPECT_EQ(g.vertex(v + 1).step, g.vertex(v).step + 1);
    EXPECT_GT(g.vertex(v + 1).frame, g.vertex(v).frame);
  }
  // The first vertex needs a full history of kept poses.
  EXPECT_EQ(g.vertex(0).step, g.settings().snippet_length - 1);
}

TEST(MotionGraph, RepetitionsBecomeCommonTemporalNeighbours) {
  const io::Motion walk = Walk();
  MotionGraph g;
  AddMotion(g, Twice(walk), "walk twice");
  const int frames = walk.num_frames();
  // The vertex of each frame (frames the 2 cm filter dropped have none).
  std::map<int, int> of_frame;
  for (int v = 0; v < g.size(); ++v) of_frame[g.vertex(v).frame] = v;
  ASSERT_GT(g.size(), 100);
  // Every vertex of the second circle is linked to the same phase of the first: the same
  // snippet (distance ~0), temporally distant (a whole circle apart).
  int tested = 0, linked = 0;
  for (int v = 0; v < g.size(); ++v) {
    const int f = g.vertex(v).frame;
    if (f < frames + 10 || f > 2 * frames - 10) continue;
    const auto partner = of_frame.lower_bound(f - frames);
    if (partner == of_frame.end()) continue;
    ++tested;
    for (int n : g.neighbours(v))
      if (std::abs(n - partner->second) <= 1) {
        ++linked;
        break;
      }
  }
  ASSERT_GT(tested, 50);
  EXPECT_GE(linked, tested * 95 / 100);
  // And no vertex is linked to a temporal neighbour of its own (Eq. 6.9).
  for (int v = 0; v < g.size(); ++v)
    for (int n : g.neighbours(v))
      EXPECT_GT(std::abs(g.vertex(n).step - g.vertex(v).step), g.settings().eps_tn);
}

TEST(MotionGraph, IdenticalSequencesAreLinkedVertexToVertex) {
  MotionGraph g;
  AddMotion(g, Walk(), "a");
  AddMotion(g, Walk(), "b");
  // The identical sequences are linked vertex to vertex.
  const int half = g.size() / 2;
  for (int v = 10; v < half - 10; ++v) {
    const auto& n = g.neighbours(v);
    EXPECT_NE(std::find(n.begin(), n.end(), v + half), n.end()) << v;
  }
}

TEST(MotionGraph, SaveAndLoadRoundTrip) {
  MotionGraph g;
  SequenceLabels labels;
  const io::Motion walk = Walk();
  labels.tracks = {"trunk", "right_hand"};
  labels.labels.assign(2, std::vector<std::string>(walk.num_frames()));
  for (int f = 0; f < walk.num_frames(); ++f) {
    labels.labels[0][f] = f < 40 ? "walk" : "turn";
    if (f % 50 < 20) labels.labels[1][f] = "swing";
  }
  AddMotion(g, walk, "walk", &labels);
  AddMotion(g, sim::MakeBuiltinMotion("wave", body::Shape::MeanMale()), "wave");
  const auto dir = testing::ScratchDir("graph_roundtrip");
  g.Save(dir / "g.umg");
  const MotionGraph h = MotionGraph::Load(dir / "g.umg");
  ASSERT_EQ(h.size(), g.size());
  EXPECT_EQ(h.num_successor_edges(), g.num_successor_edges());
  EXPECT_EQ(h.num_neighbour_edges(), g.num_neighbour_edges());
  ASSERT_EQ(h.sequences().size(), 2u);
  EXPECT_EQ(h.sequences()[1].name, "wave");
  ASSERT_EQ(h.tracks().size(), 2u);
  EXPECT_EQ(h.tracks()[1].name, "right_hand");
  for (int v = 0; v < g.size(); ++v) {
    EXPECT_EQ(h.vertex(v).frame, g.vertex(v).frame);
    EXPECT_EQ(h.vertex(v).step, g.vertex(v).step);
    EXPECT_EQ(h.pose(v), g.pose(v));
    EXPECT_EQ(0, std::memcmp(h.snippet(v), g.snippet(v), sizeof(float) * g.snippet_size()));
    EXPECT_EQ(h.successors(v), g.successors(v));
    auto a = h.neighbours(v), b = g.neighbours(v);
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    EXPECT_EQ(a, b);
    for (int t = 0; t < 2; ++t) EXPECT_EQ(h.label(v, t), g.label(v, t));
  }
  // A saved copy answers queries alike.
  const auto q = h.Near(g.snippet(g.size() / 3), 50), r = g.Near(g.snippet(g.size() / 3), 50);
  ASSERT_EQ(q.size(), r.size());
}

TEST(MotionGraph, MergeEqualsGrowingFromBothMotions) {
  MotionGraph a, b, both;
  AddMotion(a, Walk(), "walk");
  AddMotion(b, sim::MakeBuiltinMotion("turn", body::Shape::MeanMale()), "turn");
  AddMotion(both, Walk(), "walk");
  AddMotion(both, sim::MakeBuiltinMotion("turn", body::Shape::MeanMale()), "turn");
  a.Merge(b);
  ASSERT_EQ(a.size(), both.size());
  EXPECT_EQ(a.num_successor_edges(), both.num_successor_edges());
  EXPECT_EQ(a.num_neighbour_edges(), both.num_neighbour_edges());
}

}  // namespace
}  // namespace umbra::learn
