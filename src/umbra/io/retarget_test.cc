#include "umbra/io/retarget.h"

#include <gtest/gtest.h>

#include <iostream>

#include "umbra/body/kinematics.h"
#include "umbra/testing/shared_data.h"

namespace umbra::io {
namespace {

// The two skeleton conventions of the shared CMU clips. 07_03 (a walk) is kept out of the
// tests on purpose: the acceptance check runs on a clip the tests have never seen.
class RetargetCmu : public ::testing::TestWithParam<const char*> {};

TEST_P(RetargetCmu, WalkFitsWithSmallResidual) {
  const auto path = testing::SharedData(std::string("mocap/cmu/") + GetParam());
  UMBRA_REQUIRE_FILE(path);
  const BvhMotion bvh = ReadBvh(path);
  RetargetOptions options;
  options.fps = 25;
  options.count = 40;
  const RetargetResult r = Retarget(bvh, path.string(), options);
  ASSERT_EQ(r.motion.num_frames(), 40);
  EXPECT_EQ(r.motion.fps, 25);
  EXPECT_GE(r.correspondences.size(), 13u);
  // The skeletons differ (joint placement, spine), so zero is not expected; 20 mm is the
  // acceptance bound.
  EXPECT_LT(r.MeanResidual(), 20.0) << GetParam();
  std::cout << GetParam() << ": mean residual " << r.MeanResidual() << " mm, unit " << r.unit_mm
            << " mm\n";
  for (int f = 0; f < 40; ++f) {
    EXPECT_TRUE(r.motion.set->WithinLimits(r.motion.poses[f], 1e-6));
    EXPECT_LT(r.max_residual_mm[f], 80.0) << "frame " << f;
  }
  // The fitted subject is of adult size: thigh 350-550 mm.
  EXPECT_GT(r.motion.shape.lengths[19], 350);
  EXPECT_LT(r.motion.shape.lengths[19], 550);
}

INSTANTIATE_TEST_SUITE_P(Clips, RetargetCmu,
                         ::testing::Values("02_01_mb.bvh", "02_02.bvh", "16_01.bvh"));

TEST(Retarget, DetectsTheLeadingTPoseOfCmuConversions) {
  const auto daz = testing::SharedData("mocap/cmu/10_02.bvh");
  const auto mb = testing::SharedData("mocap/cmu/02_01_mb.bvh");
  UMBRA_REQUIRE_FILE(daz);
  UMBRA_REQUIRE_FILE(mb);
  const BvhMotion with_tpose = ReadBvh(daz);
  EXPECT_TRUE(HasLeadingRestPose(with_tpose));
  EXPECT_LE(LeadingRestPoseFrames(with_tpose), 12);
  EXPECT_FALSE(HasLeadingRestPose(ReadBvh(mb)));
  // Retargeted without it, no joint moves more than 150 mm between frames at 25 fps in the
  // first second of the kick.
  RetargetOptions options;
  options.count = 25;
  const RetargetResult r = Retarget(with_tpose, daz.string(), options);
  const JointTrack joints = ComputeJointTrack(r.motion);
  for (int f = 0; f + 1 < joints.num_frames(); ++f)
    EXPECT_LT((joints.positions[f + 1] - joints.positions[f]).colwise().norm().maxCoeff(), 150.0)
        << "frame " << f;
}

TEST(Retarget, RecoversUmbraOwnMotionExactly) {
  // A motion of umbra's own skeleton, exported to BVH and retargeted back: the correspondences
  // are exact, so the residual must vanish (up to the solver's tolerance).
  Motion m;
  m.set = &body::ParameterSet::Tracking();
  m.fps = 25;
  for (int f = 0; f < 10; ++f) {
    Eigen::VectorXd p = m.set->NullPose();
    p[m.set->Find("USL.rn")] = 0.05 * f;
    p[m.set->Find("OSR.rb")] = 0.3 - 0.03 * f;
    p[m.set->Find("UAL.rn")] = -0.1 * f;
    p[m.set->Find("BEC.x")] = 20.0 * f;
    m.poses.push_back(p);
  }
  BvhMotion bvh = MotionToBvh(m);
  // Rename to a convention the matcher knows.
  const std::pair<const char*, const char*> names[] = {
      {"OSL", "LeftUpLeg"},    {"USL", "LeftLeg"},      {"FUL", "LeftFoot"},
      {"FBL", "LeftToeBase"},  {"OSR", "RightUpLeg"},   {"USR", "RightLeg"},
      {"FUR", "RightFoot"},    {"FBR", "RightToeBase"}, {"OAL", "LeftArm"},
      {"UAL", "LeftForeArm"},  {"HAL", "LeftHand"},     {"OAR", "RightArm"},
      {"UAR", "RightForeArm"}, {"HAR", "RightHand"},    {"KO", "Head"}};
  for (auto [from, to] : names) bvh.joints[bvh.FindJoint(from)].name = to;
  RetargetOptions options;
  options.fps = 0;
  options.unit_mm = 1.0;
  options.temporal_prior_mm_per_rad = 0.01;
  const RetargetResult r = Retarget(bvh, "umbra.bvh", options);
  EXPECT_LT(r.MeanResidual(), 1.0);
  EXPECT_NEAR(r.motion.shape.lengths[19], m.shape.lengths[19], 0.5);
}

TEST(MotionToBvh, ReadBackReproducesJointPositions) {
  Motion m;
  m.set = &body::ParameterSet::Full();
  m.fps = 25;
  for (int f = 0; f < 5; ++f) {
    Eigen::VectorXd p = m.set->NullPose({100.0 * f, -50, 950});
    for (int i = 3; i < p.size(); ++i) {
      const auto& q = m.set->parameter(i);
      p[i] = q.min + (q.max - q.min) * (0.2 + 0.15 * f);
      if (q.part == body::kBEC) p[i] = 0.4 * f - 0.8;
    }
    m.poses.push_back(p);
  }
  const auto dir = testing::ScratchDir("umbra_bvh");
  WriteBvh(dir / "m.bvh", MotionToBvh(m));
  const BvhMotion back = ReadBvh(dir / "m.bvh");
  const body::BodyModel model(m.shape);
  body::PoseState state(model);
  const Eigen::Matrix3d to_umbra = BvhToUmbraWorld();
  for (int f = 0; f < 5; ++f) {
    state.Update(m.set->ToAngles(m.poses[f]));
    const auto world = BvhWorldPositions(back, f);
    for (int part = 0; part < body::kNumParts; ++part) {
      const int j = back.FindJoint(body::Part(part).name);
      ASSERT_GE(j, 0);
      EXPECT_LT((to_umbra * world[j] - state.JointCentre(part)).norm(), 1e-6)
          << body::Part(part).name << " frame " << f;
    }
    const int toe = back.FindJoint("FBLEnd");
    ASSERT_GE(toe, 0);
    EXPECT_LT((to_umbra * world[toe] - state.EndPoint(body::kFBL0)).norm(), 1e-6);
  }
}

}  // namespace
}  // namespace umbra::io
