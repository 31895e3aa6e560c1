// The CC_Base rig (Character Creator / iClone, 100 joints, centimetres, 60 fps) of the
// cmu-labelled clips is retargeted like the CMU conventions: the subject stands on the floor
// with a human stature, and a CC_Base walk agrees with a walk of the DAZ-style convention.
#include <gtest/gtest.h>

#include "umbra/body/kinematics.h"
#include "umbra/io/retarget.h"
#include "umbra/testing/shared_data.h"

namespace umbra::io::retarget_cc_test {
namespace {

std::filesystem::path Clip(const std::string& name) {
  return testing::SharedData("mocap/cmu-labelled/" + name + ".bvh");
}

RetargetResult Import(const std::string& name, int start, int count) {
  RetargetOptions o;
  o.fps = 25;
  o.start = start;
  o.count = count;
  return Retarget(ReadBvh(Clip(name)), Clip(name).string(), o);
}

struct Gait {
  double stature_mm = 0;       // highest skull top
  double lowest_toe_mm = 1e9;  // lowest toe tip
  double pelvis_mm = 0;        // mean pelvis height
  double speed_mm_s = 0;       // mean horizontal pelvis speed
  double knee_deg = 0;         // largest knee flexion
};

Gait Measure(const Motion& m) {
  const body::BodyModel model(m.shape);
  body::PoseState state(model);
  Gait g;
  Eigen::Vector3d first = Eigen::Vector3d::Zero(), last = Eigen::Vector3d::Zero();
  const int knee = m.set->Find("USL.rn");
  for (int f = 0; f < m.num_frames(); ++f) {
    state.Update(m.set->ToAngles(m.poses[f]));
    const auto p = state.JointPoints();
    g.stature_mm = std::max(g.stature_mm, p[body::FindJointPoint("KO0")].z());
    g.lowest_toe_mm = std::min({g.lowest_toe_mm, p[body::FindJointPoint("FBL0")].z(),
                                p[body::FindJointPoint("FBR0")].z()});
    g.pelvis_mm += p[body::kBEC].z() / m.num_frames();
    g.knee_deg = std::max(g.knee_deg, m.poses[f][knee] * 180 / 3.14159265358979);
    if (f == 0) first = p[body::kBEC];
    last = p[body::kBEC];
  }
  g.speed_mm_s = (last - first).head<2>().norm() / ((m.num_frames() - 1) / m.fps);
  return g;
}

TEST(RetargetCcBase, PunchStandsOnTheFloorWithAHumanStature) {
  UMBRA_REQUIRE_FILE(Clip("02_05"));
  const BvhMotion bvh = ReadBvh(Clip("02_05"));
  EXPECT_EQ(bvh.joints.size() - std::count_if(bvh.joints.begin(), bvh.joints.end(),
                                              [](const BvhJoint& j) { return j.is_end_site; }),
            100u);
  EXPECT_EQ(bvh.fps(), 60.0);
  // All fifteen umbra joints are found on the rig.
  EXPECT_EQ(MatchJoints(bvh, "02_05").size(), 15u);
  const RetargetResult r = Import("02_05", 0, 60);
  // The rig is in centimetres: the fitted unit is about 10 mm (the subject's size may differ
  // from the mean male's by some percent).
  EXPECT_GT(r.unit_mm, 8.5);
  EXPECT_LT(r.unit_mm, 11.5);
  EXPECT_LT(r.MeanResidual(), 25.0);
  const Gait g = Measure(r.motion);
  EXPECT_GT(g.stature_mm, 1550);
  EXPECT_LT(g.stature_mm, 1950);
  EXPECT_GT(g.lowest_toe_mm, -30);  // the feet touch the floor, not below it
  EXPECT_LT(g.lowest_toe_mm, 60);
  EXPECT_GT(g.pelvis_mm, 800);
  EXPECT_LT(g.pelvis_mm, 1150);
  // The CC_Base file's first frame is CMU frame 2 at 60 fps; no T-pose is dropped.
  EXPECT_LT(r.source_start_s, 0.1);
}

TEST(RetargetCcBase, AWalkAgreesWithADazStyleWalk) {
  // 06_11 (CC_Base) walks in its first two seconds; 07_01 (DAZ-style, 120 fps) walks
  // throughout. Different subjects, the same activity: speed, knee flexion, pelvis height and
  // stature within the spread of human walking.
  UMBRA_REQUIRE_FILE(Clip("06_11"));
  UMBRA_REQUIRE_FILE(Clip("07_01"));
  const Gait cc = Measure(Import("06_11", 0, 40).motion);
  const Gait daz = Measure(Import("07_01", 0, 40).motion);
  for (const Gait& g : {cc, daz}) {
    EXPECT_GT(g.speed_mm_s, 700);
    EXPECT_LT(g.speed_mm_s, 2000);
    EXPECT_GT(g.knee_deg, 35);
    EXPECT_LT(g.knee_deg, 90);
  }
  // The CC_Base walk keeps its feet on the floor (the DAZ-style conversions do not: their toes
  // dip some 6 cm below it, a property of those files).
  EXPECT_GT(cc.lowest_toe_mm, -30);
  EXPECT_LT(cc.lowest_toe_mm, 60);
  EXPECT_NEAR(cc.speed_mm_s / daz.speed_mm_s, 1.0, 0.4);
  EXPECT_NEAR(cc.knee_deg / daz.knee_deg, 1.0, 0.35);
  EXPECT_NEAR(cc.pelvis_mm / daz.pelvis_mm, 1.0, 0.12);
  EXPECT_NEAR(cc.stature_mm / daz.stature_mm, 1.0, 0.12);
}

}  // namespace
}  // namespace umbra::io::retarget_cc_test
