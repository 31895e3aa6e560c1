// Activity recognition (6.1.3): a clip used in training is recognised with its labels, motion
// far from every snippet is "unknown", and the HMM removes an isolated wrong label but keeps a
// real change of activity.
#include "umbra/learn/activity.h"

#include <gtest/gtest.h>

#include <limits>

#include "umbra/sim/builtin_motion.h"

namespace umbra::learn {
namespace {

io::Motion Builtin(const char* name) {
  return sim::MakeBuiltinMotion(name, body::Shape::MeanMale());
}

SequenceLabels AllFrames(const io::Motion& m, const std::string& label) {
  SequenceLabels l;
  l.tracks = {kDefaultTrack};
  l.labels = {std::vector<std::string>(m.num_frames(), label)};
  return l;
}

MotionGraph LabelledGraph() {
  MotionGraph g;
  for (const char* name : {"walk-circle", "wave", "bend"}) {
    const io::Motion m = Builtin(name);
    const SequenceLabels l = AllFrames(m, name);
    AddMotion(g, m, name, &l);
  }
  return g;
}

TEST(Activity, ATrainingClipIsRecognisedWithItsLabels) {
  const MotionGraph g = LabelledGraph();
  for (const char* name : {"walk-circle", "wave", "bend"}) {
    const io::Motion m = Builtin(name);
    // From the frame of the sequence's first vertex on, the history is the training one.
    int first = -1;
    for (int v = 0; v < g.size() && first < 0; ++v)
      if (g.sequences()[g.vertex(v).sequence].name == name) first = g.vertex(v).frame;
    ASSERT_GE(first, 0);
    for (bool smooth : {false, true}) {
      RecognitionOptions o;
      o.smooth = smooth;
      const Recognition r = RecognizeMotion(g, m, o);
      ASSERT_EQ(r.labels.num_frames(), m.num_frames());
      int right = 0, counted = 0;
      for (int f = first; f < m.num_frames(); ++f, ++counted)
        right += r.labels.labels[0][f] == name;
      EXPECT_GE(right, counted * 98 / 100) << name << (smooth ? " smoothed" : " raw");
    }
  }
}

TEST(Activity, MotionFarFromEverySnippetIsUnknown) {
  MotionGraph g;
  const io::Motion wave = Builtin("wave");
  const SequenceLabels l = AllFrames(wave, "wave");
  AddMotion(g, wave, "wave", &l);
  RecognitionOptions o;
  o.smooth = false;
  const Recognition r = RecognizeMotion(g, Builtin("walk-circle"), o);
  int unknown = 0;
  for (const auto& label : r.raw.labels[0]) unknown += label == kUnknownLabel;
  EXPECT_GE(unknown, r.raw.num_frames() * 9 / 10);
}

// Matches of `frames` frames: class 0 at d0, class 1 at d1 (infinity: no vertex).
std::vector<FrameMatch> Matches(const std::vector<std::pair<double, double>>& d) {
  std::vector<FrameMatch> out;
  for (const auto& [a, b] : d) {
    FrameMatch m;
    m.class_distance = {{a, b}};
    m.best_distance = std::min(a, b);
    out.push_back(m);
  }
  return out;
}

TEST(Activity, SmoothingRemovesAnIsolatedWrongLabel) {
  const MotionGraph g = [] {
    MotionGraph h;
    const io::Motion walk = Builtin("walk-circle"), wave = Builtin("wave");
    const SequenceLabels a = AllFrames(walk, "walk"), b = AllFrames(wave, "wave");
    AddMotion(h, walk, "walk", &a);
    AddMotion(h, wave, "wave", &b);
    return h;
  }();
  const ActivityRecognizer rec(g);
  // The graph's successor edges stay within a class: self-transitions dominate.
  const Eigen::MatrixXd& a = rec.Transitions(0);
  EXPECT_NEAR(a.row(0).sum(), 1.0, 1e-12);
  EXPECT_GT(a(0, 0), 0.95);
  EXPECT_LT(a(0, 1), 0.02);
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<std::pair<double, double>> d(40, {20.0, inf});
  d[17] = {60.0, 10.0};  // one frame closer to "wave"
  const auto matches = Matches(d);
  EXPECT_EQ(rec.Classify(matches[17])[0], 1);
  const std::vector<int> path = rec.Smooth(0, matches);
  for (int f = 0; f < 40; ++f) EXPECT_EQ(path[f], 0) << f;
}

TEST(Activity, SmoothingKeepsARealChange) {
  MotionGraph g;
  const io::Motion walk = Builtin("walk-circle"), wave = Builtin("wave");
  const SequenceLabels a = AllFrames(walk, "walk"), b = AllFrames(wave, "wave");
  AddMotion(g, walk, "walk", &a);
  AddMotion(g, wave, "wave", &b);
  const ActivityRecognizer rec(g);
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<std::pair<double, double>> d(30, {15.0, inf});
  d.insert(d.end(), 30, {inf, 15.0});
  const std::vector<int> path = rec.Smooth(0, Matches(d));
  // The switch costs log(1/a(0,1)) ~ 5 nats; each frame of "wave" matched at 15 mm against no
  // "walk" vertex within 150 mm gains (300^2 - 15^2) / (2 * 50^2) ~ 18 nats: the switch is at
  // the change itself.
  for (int f = 0; f < 60; ++f) EXPECT_EQ(path[f], f < 30 ? 0 : 1) << f;
}

TEST(Activity, NothingWithinTheRadiusIsUnknown) {
  MotionGraph g;
  const io::Motion walk = Builtin("walk-circle");
  const SequenceLabels a = AllFrames(walk, "walk");
  AddMotion(g, walk, "walk", &a);
  const ActivityRecognizer rec(g);
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<std::pair<double, double>> d(20, {inf, inf});
  FrameMatch m;
  m.class_distance = {{inf}};
  EXPECT_EQ(rec.Classify(m)[0], -1);
  std::vector<FrameMatch> ms(20, m);
  for (int c : rec.Smooth(0, ms)) EXPECT_EQ(c, -1);
}

}  // namespace
}  // namespace umbra::learn
