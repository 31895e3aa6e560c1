#include "umbra/io/motion_file.h"

#include <gtest/gtest.h>

#include <random>

#include "umbra/testing/shared_data.h"

namespace umbra::io {
namespace {

TEST(MotionFile, RoundTripIsExact) {
  const auto dir = testing::ScratchDir("motion_roundtrip");
  std::mt19937 rng(3);
  for (const auto& name : body::ParameterSet::Names()) {
    Motion m;
    m.set = &body::ParameterSet::Get(name);
    m.fps = 30;
    m.first_frame = 7;
    m.shape.lengths[19] = 444.25;
    for (int f = 0; f < 4; ++f) {
      Eigen::VectorXd p = m.set->NullPose();
      for (int i = 0; i < p.size(); ++i) {
        const auto& q = m.set->parameter(i);
        if (q.kind != body::Parameter::Kind::kTranslation)
          p[i] = std::uniform_real_distribution<double>(q.min, q.max)(rng);
      }
      m.set->Clamp(p);
      m.poses.push_back(p);
    }
    WriteMotion(dir / "m.json", m);
    const Motion back = ReadMotion(dir / "m.json");
    EXPECT_EQ(back.set, m.set);
    EXPECT_EQ(back.fps, 30);
    EXPECT_EQ(back.first_frame, 7);
    EXPECT_EQ(back.shape.lengths, m.shape.lengths);
    EXPECT_EQ(back.shape.slice_scales, m.shape.slice_scales);
    ASSERT_EQ(back.num_frames(), 4);
    // JSON keeps 17 significant digits; the degree conversion costs at most a few ulps.
    for (int f = 0; f < 4; ++f)
      EXPECT_LT((back.poses[f] - m.poses[f]).cwiseAbs().maxCoeff(), 1e-12) << name;
  }
}

TEST(MotionFile, StoresAnglesInDegrees) {
  const auto& set = body::ParameterSet::Tracking();
  Eigen::VectorXd p = set.NullPose();
  p[set.Find("USL.rn")] = 3.14159265358979323846 / 2;
  const Eigen::VectorXd v = PoseToFileUnits(set, p);
  EXPECT_NEAR(v[set.Find("USL.rn")], 90.0, 1e-12);
  EXPECT_EQ(v[set.Find("US.qn")], 0.5);
  EXPECT_EQ(v[set.Find("BEC.z")], 1000.0);
}

}  // namespace
}  // namespace umbra::io
