#include "umbra/initialize/key_poses.h"

#include <gtest/gtest.h>

#include <limits>
#include <set>

#include "umbra/body/kinematics.h"
#include "umbra/body/pose.h"

namespace umbra::initialize {
namespace {

using body::ParameterSet;

const ParameterSet& Set() { return ParameterSet::Tracking(); }

std::array<Eigen::Vector3d, body::kNumJointPoints> Joints(const Eigen::VectorXd& pose) {
  static const body::BodyModel model;
  body::PoseState state(model);
  state.Update(Set().ToAngles(pose));
  return state.JointPoints();
}

const KeyPose& Get(const std::string& name) {
  for (const KeyPose& k : KeyPoses())
    if (k.name == name) return k;
  ADD_FAILURE() << "no key pose " << name;
  return KeyPoses().front();
}

TEST(KeyPoses, AreWithinTheJointLimitsAtTheOriginFacingForwards) {
  std::set<std::string> names;
  ASSERT_GE(KeyPoses().size(), 5u);
  for (const KeyPose& k : KeyPoses()) {
    EXPECT_TRUE(names.insert(k.name).second) << k.name;
    ASSERT_EQ(k.pose.size(), Set().size()) << k.name;
    EXPECT_TRUE(Set().WithinLimits(k.pose)) << k.name;
    for (const char* p : {"BEC.x", "BEC.y", "BEC.z"})
      EXPECT_EQ(k.pose[Set().Find(p)], 0.0) << k.name;
  }
  for (const char* n :
       {"standing", "walking-left", "walking-right", "seated", "arms-raised", "bent-over"})
    EXPECT_TRUE(names.count(n)) << n;
}

TEST(KeyPoses, LookLikeTheirNames) {
  // Heights relative to the pelvis (mean man, pelvis at the origin).
  const auto standing = Joints(Get("standing").pose);
  const double head = standing[body::kNumParts + body::kKO0].z();
  EXPECT_GT(head, 700.0);  // top of the skull some 800 mm above the pelvis
  // Walking: the leading foot is ahead of the trailing one (world +x is forwards).
  const auto left = Joints(Get("walking-left").pose);
  EXPECT_GT(left[body::kFUL].x() - left[body::kFUR].x(), 200.0);
  const auto right = Joints(Get("walking-right").pose);
  EXPECT_GT(right[body::kFUR].x() - right[body::kFUL].x(), 200.0);
  // Seated: knees forward at hip height, ankles below the knees, hands over the thighs.
  const auto seated = Joints(Get("seated").pose);
  for (const int knee : {body::kUSL, body::kUSR}) {
    EXPECT_GT(seated[knee].x(), 350.0);
    EXPECT_NEAR(seated[knee].z(), seated[body::kOSL].z(), 80.0);
  }
  EXPECT_LT(seated[body::kFUL].z(), seated[body::kUSL].z() - 350.0);
  for (const int wrist : {body::kHAL, body::kHAR}) {
    EXPECT_GT(seated[wrist].x(), 150.0);
    EXPECT_LT(seated[wrist].z(), seated[body::kOSL].z() + 250.0);
  }
  // Arms raised: the wrists above the top of the head.
  const auto raised = Joints(Get("arms-raised").pose);
  for (const int wrist : {body::kHAL, body::kHAR})
    EXPECT_GT(raised[wrist].z(), raised[body::kNumParts + body::kKO0].z());
  // One arm raised: its wrist above the head, the other's below the shoulders.
  const auto left_up = Joints(Get("left-arm-raised").pose);
  EXPECT_GT(left_up[body::kHAL].z(), left_up[body::kNumParts + body::kKO0].z());
  EXPECT_LT(left_up[body::kHAR].z(), left_up[body::kOAR].z() - 300.0);
  const auto right_up = Joints(Get("right-arm-raised").pose);
  EXPECT_GT(right_up[body::kHAR].z(), right_up[body::kNumParts + body::kKO0].z());
  // Arms forward: the wrists well ahead of the shoulders, near their height.
  const auto forward = Joints(Get("arms-forward").pose);
  for (const int side : {0, 1}) {
    const int wrist = side ? body::kHAR : body::kHAL, shoulder = side ? body::kOAR : body::kOAL;
    EXPECT_GT(forward[wrist].x() - forward[shoulder].x(), 450.0);
    EXPECT_NEAR(forward[wrist].z(), forward[shoulder].z(), 150.0);
  }
  // Bent over: the head forward of the pelvis and lower than standing.
  const auto bent = Joints(Get("bent-over").pose);
  EXPECT_GT(bent[body::kNumParts + body::kKO0].x(), 250.0);
  EXPECT_LT(bent[body::kNumParts + body::kKO0].z(), head - 150.0);
}

TEST(KeyPoses, PlacedOnTheFloorAtTheFootprint) {
  const body::BodyModel model;
  for (const KeyPose& k : KeyPoses()) {
    const Eigen::VectorXd p = PlaceKeyPose(model, k.pose, 1.0, {1200.0, -300.0}, 50.0);
    EXPECT_DOUBLE_EQ(p[Set().Find("BEC.x")], 1200.0);
    EXPECT_DOUBLE_EQ(p[Set().Find("BEC.y")], -300.0);
    EXPECT_NEAR(p[Set().Find("BEC.rt")], k.pose[Set().Find("BEC.rt")] + 1.0, 1e-12);
    body::PoseState state(model);
    state.Update(Set().ToAngles(p));
    float lowest = std::numeric_limits<float>::infinity();
    for (const auto& v : state.WorldVertices()) lowest = std::min(lowest, v.z());
    EXPECT_NEAR(lowest, 50.0, 1e-3) << k.name;
  }
}

}  // namespace
}  // namespace umbra::initialize
