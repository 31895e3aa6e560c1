#include "umbra/io/joint_track.h"

#include <gtest/gtest.h>

#include "umbra/body/skeleton.h"
#include "umbra/testing/shared_data.h"

namespace umbra::io {
namespace {

TEST(JointTrack, HeaderUsesThesisNames) {
  const auto names = UmbraJointNames();
  ASSERT_EQ(names.size(), static_cast<size_t>(body::kNumJointPoints));
  EXPECT_EQ(names.front(), "BEC");
  EXPECT_EQ(names[body::kNumParts + body::kKO0], "KO0");
  const auto dir = testing::ScratchDir("joint_header");
  JointTrack t;
  t.names = {"BEC", "KO0"};
  t.AddFrame(0, 0.0, Eigen::Matrix3Xd::Zero(3, 2));
  WriteJointTrack(dir / "j.csv", t);
  std::ifstream in(dir / "j.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "frame,time_s,BEC_x,BEC_y,BEC_z,KO0_x,KO0_y,KO0_z");
}

TEST(JointTrack, RoundTripKeepsValuesToPrintedPrecision) {
  const auto dir = testing::ScratchDir("joint_roundtrip");
  JointTrack t;
  t.names = UmbraJointNames();
  for (int f = 0; f < 5; ++f)
    t.AddFrame(10 + f, (10 + f) / 25.0, Eigen::Matrix3Xd::Random(3, t.names.size()) * 1000);
  WriteJointTrack(dir / "j.csv", t);
  const JointTrack back = ReadJointTrack(dir / "j.csv");
  ASSERT_EQ(back.names, t.names);
  ASSERT_EQ(back.num_frames(), 5);
  for (int f = 0; f < 5; ++f) {
    EXPECT_EQ(back.frames[f], 10 + f);
    EXPECT_NEAR(back.times[f], t.times[f], 1e-6);
    // Written with 0.01 mm resolution: rounding error at most 0.005 mm.
    EXPECT_LE((back.positions[f] - t.positions[f]).cwiseAbs().maxCoeff(), 0.005 + 1e-9);
  }
}

TEST(JointTrackWriter, AppendContinuesAFile) {
  const auto dir = testing::ScratchDir("joint_append");
  const std::vector<std::string> names = {"A", "B"};
  {
    JointTrackWriter w(dir / "j.csv", names);
    w.Write(0, 0.0, Eigen::Matrix3Xd::Ones(3, 2));
  }
  {
    JointTrackWriter w(dir / "j.csv", names, /*append=*/true);
    w.Write(1, 0.04, Eigen::Matrix3Xd::Ones(3, 2) * 2);
  }
  const JointTrack t = ReadJointTrack(dir / "j.csv");
  ASSERT_EQ(t.num_frames(), 2);
  EXPECT_EQ(t.positions[1](0, 1), 2.0);
}

}  // namespace
}  // namespace umbra::io
