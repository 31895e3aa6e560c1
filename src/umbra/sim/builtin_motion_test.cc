// Builtin motions: within the joint limits, within the biomechanical velocity limits at 25 fps
// (3.3.2), standing on the floor, and refusing unknown names.
#include "umbra/sim/builtin_motion.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "umbra/body/kinematics.h"
#include "umbra/math/rotation.h"
#include "umbra/util/error.h"

namespace umbra::sim {
namespace {

class BuiltinMotionTest : public ::testing::TestWithParam<std::string> {};

TEST_P(BuiltinMotionTest, WithinLimitsAndVelocityLimitsAt25Fps) {
  const io::Motion m = MakeBuiltinMotion(GetParam(), body::Shape::MeanMale());
  const body::ParameterSet& set = *m.set;
  EXPECT_EQ(set.name(), "tracking");
  ASSERT_GT(m.num_frames(), 50);
  EXPECT_EQ(m.num_frames(), static_cast<int>(std::lround(BuiltinMotionSeconds(GetParam()) * 25.0)));
  // The biomechanical limits themselves: sigma = vmax / fps (3.3.2, capped at 12.5 deg as in
  // 4.2; the root translation at 1.5 m/s).
  const Eigen::VectorXd sigma = set.InterFrameSigma(25.0);
  Eigen::VectorXd worst = Eigen::VectorXd::Zero(set.size());
  for (int f = 0; f < m.num_frames(); ++f) {
    EXPECT_TRUE(set.WithinLimits(m.poses[f], 1e-9)) << "frame " << f;
    if (f == 0) continue;
    Eigen::VectorXd d = (m.poses[f] - m.poses[f - 1]).cwiseAbs();
    for (const char* root : {"BEC.rt", "BEC.rn", "BEC.rb"}) {
      const int i = set.Find(root);
      d[i] = std::abs(math::WrapAngle(m.poses[f][i] - m.poses[f - 1][i]));
    }
    worst = worst.cwiseMax(d);
  }
  for (int i = 0; i < set.size(); ++i)
    EXPECT_LE(worst[i], sigma[i] + 1e-9) << GetParam() << ": " << set.parameter(i).name << " moves "
                                         << worst[i] << " per frame, the limit is " << sigma[i];
}

TEST_P(BuiltinMotionTest, StandsOnTheFloor) {
  const io::Motion m = MakeBuiltinMotion(GetParam(), body::Shape::MeanMale(), {25.0, 0, 40});
  ASSERT_EQ(m.num_frames(), 40);
  const body::BodyModel model(m.shape);
  body::PoseState state(model);
  for (int f = 0; f < m.num_frames(); ++f) {
    state.Update(m.set->ToAngles(m.poses[f]));
    float lowest = 1e9f;
    for (const Eigen::Vector3f& v : state.WorldVertices()) lowest = std::min(lowest, v.z());
    EXPECT_NEAR(lowest, 0.0f, 0.5f) << GetParam() << " frame " << f;
  }
}

INSTANTIATE_TEST_SUITE_P(All, BuiltinMotionTest, ::testing::ValuesIn(BuiltinMotionNames()));

TEST(BuiltinMotion, WalkCircleFollowsTheCircle) {
  const io::Motion m = MakeBuiltinMotion("walk-circle", body::Shape::MeanMale());
  const body::ParameterSet& set = *m.set;
  const int ix = set.Find("BEC.x"), iy = set.Find("BEC.y");
  for (int f = 0; f < m.num_frames(); f += 10)
    EXPECT_NEAR(std::hypot(m.poses[f][ix], m.poses[f][iy]), 1500.0, 1.0);
  // One full circle: back at the start.
  EXPECT_NEAR(m.poses.back()[ix], m.poses.front()[ix], 80.0);
  EXPECT_NEAR(m.poses.back()[iy], m.poses.front()[iy], 80.0);
}

TEST(BuiltinMotion, StartOffsetsTime) {
  const io::Motion a = MakeBuiltinMotion("wave", body::Shape::MeanMale(), {25.0, 0, 20});
  const io::Motion b = MakeBuiltinMotion("wave", body::Shape::MeanMale(), {25.0, 10, 10});
  EXPECT_EQ(b.first_frame, 10);
  for (int f = 0; f < 10; ++f) EXPECT_TRUE(a.poses[10 + f].isApprox(b.poses[f], 1e-12));
}

TEST(BuiltinMotion, RefusesUnknownNames) {
  try {
    MakeBuiltinMotion("moonwalk", body::Shape::MeanMale());
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("moonwalk"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("walk-circle"));
  }
}

}  // namespace
}  // namespace umbra::sim
