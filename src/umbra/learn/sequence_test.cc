// Labelled sequences: resampling keeps the motion and its labels, concatenation is continuous
// at the joins, starts each clip where the previous ended and keeps every frame's label.
#include "umbra/learn/sequence.h"

#include <gtest/gtest.h>

#include "umbra/learn/snippet.h"
#include "umbra/math/rotation.h"
#include "umbra/sim/builtin_motion.h"

namespace umbra::learn {
namespace {

LabelledMotion Clip(const char* name, double fps = 25) {
  sim::BuiltinMotionOptions o;
  o.fps = fps;
  LabelledMotion c;
  c.name = name;
  c.motion = sim::MakeBuiltinMotion(name, body::Shape::MeanMale(), o);
  c.labels.tracks = {kDefaultTrack};
  c.labels.labels = {std::vector<std::string>(c.motion.num_frames(), name)};
  for (int f = 0; f < c.motion.num_frames(); ++f) c.labels.frames.push_back(f);
  return c;
}

double LargestJointStep(const io::Motion& m, int from, int to) {
  const JointComputer joints(*m.set);
  double worst = 0;
  for (int f = std::max(1, from); f < std::min(to, m.num_frames()); ++f) {
    const auto a = joints.Compute(m.poses[f - 1]), b = joints.Compute(m.poses[f]);
    worst = std::max(worst, (a.world - b.world).colwise().norm().maxCoeff());
  }
  return worst;
}

TEST(Sequence, ResamplingKeepsTimeAndLabels) {
  const LabelledMotion c = Clip("wave", 50);
  const LabelledMotion r = Resample(c, 25);
  EXPECT_EQ(r.motion.num_frames(), (c.motion.num_frames() - 1) / 2 + 1);
  const JointComputer joints(*c.motion.set);
  // Every second source frame is a resampled frame exactly.
  for (int k = 0; k < r.motion.num_frames(); ++k)
    EXPECT_LT(
        MeanJointStep(joints.Compute(r.motion.poses[k]), joints.Compute(c.motion.poses[2 * k])),
        1e-6);
  EXPECT_EQ(r.labels.labels[0].front(), "wave");
}

TEST(Sequence, ConcatenationIsContinuousAndKeepsLabels) {
  const std::vector<LabelledMotion> clips = {Clip("walk-line"), Clip("wave"), Clip("walk-line")};
  const LabelledMotion s = Concatenate(clips, {});
  int total = 0;
  for (const auto& c : clips) total += c.motion.num_frames();
  ASSERT_EQ(s.motion.num_frames(), total);
  ASSERT_EQ(s.labels.num_frames(), total);
  const int a = clips[0].motion.num_frames(), b = a + clips[1].motion.num_frames();
  EXPECT_EQ(s.labels.labels[0][a - 1], "walk-line");
  EXPECT_EQ(s.labels.labels[0][a], "wave");
  EXPECT_EQ(s.labels.labels[0][b], "walk-line");
  // No jump at the joins larger than the clips' own fastest joint motion (walking, 25 fps).
  const double within = LargestJointStep(clips[0].motion, 0, a);
  EXPECT_LT(LargestJointStep(s.motion, a - 2, a + 15), 1.3 * within);
  EXPECT_LT(LargestJointStep(s.motion, b - 2, b + 15), 1.3 * within);
  // The second walk starts where the wave ended and faces the same way.
  const body::ParameterSet& set = *s.motion.set;
  const int x = set.Find("BEC.x"), y = set.Find("BEC.y");
  EXPECT_NEAR(s.motion.poses[b][x], s.motion.poses[b - 1][x], 60);
  EXPECT_NEAR(s.motion.poses[b][y], s.motion.poses[b - 1][y], 60);
  EXPECT_NEAR(
      math::WrapAngle(Heading(set, s.motion.poses[b]) - Heading(set, s.motion.poses[b - 1])), 0,
      0.1);
}

TEST(Sequence, TurnAndShiftTurnsTheHeading) {
  const LabelledMotion c = Clip("walk-line");
  const body::ParameterSet& set = *c.motion.set;
  const Eigen::VectorXd p = c.motion.poses[10];
  const Eigen::VectorXd q = TurnAndShift(set, p, 0.7, {0, 0}, {100, 200});
  EXPECT_NEAR(math::WrapAngle(Heading(set, q) - Heading(set, p)), 0.7, 1e-9);
  // The body is moved rigidly: joint distances to the pelvis are unchanged.
  const JointComputer joints(set);
  const auto a = joints.Compute(p), b = joints.Compute(q);
  for (int j = 0; j < kSnippetJoints; ++j)
    EXPECT_NEAR((a.world.col(j) - a.world.col(0)).norm(), (b.world.col(j) - b.world.col(0)).norm(),
                1e-6);
}

}  // namespace
}  // namespace umbra::learn
