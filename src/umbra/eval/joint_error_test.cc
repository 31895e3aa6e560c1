#include "umbra/eval/joint_error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "umbra/testing/shared_data.h"
#include "umbra/util/error.h"

namespace umbra::eval {
namespace {

io::JointTrack Track(double offset_x, int first_frame, int frames) {
  io::JointTrack t;
  t.names = io::UmbraJointNames();
  for (int f = 0; f < frames; ++f) {
    Eigen::Matrix3Xd p = Eigen::Matrix3Xd::Zero(3, t.names.size());
    for (int j = 0; j < p.cols(); ++j) p.col(j) = Eigen::Vector3d(j * 10.0 + offset_x, f, 1000);
    t.AddFrame(first_frame + f, (first_frame + f) / 25.0, p);
  }
  return t;
}

TEST(JointError, ConstantOffsetGivesThatError) {
  const auto s = CompareJointTracks(Track(0, 0, 10), Track(7.5, 0, 10));
  ASSERT_EQ(s.frames.size(), 10u);
  EXPECT_NEAR(s.mean_mm, 7.5, 1e-12);
  EXPECT_NEAR(s.max_mm, 7.5, 1e-12);
  EXPECT_NEAR(s.rmse_mm, 7.5, 1e-12);
  EXPECT_EQ(s.joints.size(), 15u);
}

TEST(JointError, MatchesFramesByNumber) {
  const auto s = CompareJointTracks(Track(0, 0, 10), Track(3, 5, 10));
  ASSERT_EQ(s.frames.size(), 5u);
  EXPECT_EQ(s.frames.front().frame, 5);
}

TEST(JointError, SingleJointErrorIsAveragedOverTheSet) {
  io::JointTrack t = Track(0, 0, 3), e = Track(0, 0, 3);
  e.positions[1].col(e.Find("HAL")) += Eigen::Vector3d(0, 0, 150);
  const auto s = CompareJointTracks(t, e);
  EXPECT_NEAR(s.frames[1].mean_mm, 10.0, 1e-12);  // 150 / 15 joints
  EXPECT_EQ(s.frames[1].worst_joint, "HAL");
  EXPECT_EQ(s.worst_frame, 1);
  EXPECT_NEAR(s.max_mm, 150.0, 1e-12);
}

TEST(JointErrorBadArg, MissingJointOrNoCommonFrame) {
  io::JointTrack t = Track(0, 0, 3);
  io::JointTrack e;
  e.names = {"BEC"};
  e.AddFrame(0, 0, Eigen::Matrix3Xd::Zero(3, 1));
  EXPECT_THAT([&] { CompareJointTracks(t, e, EvaluationJoints(), "a.csv", "b.csv"); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("b.csv")));
  EXPECT_THROW(CompareJointTracks(Track(0, 0, 3), Track(0, 10, 3)), InputError);
}

TEST(JointError, WritesCsvAndPlot) {
  const auto dir = testing::ScratchDir("joint_error_out");
  const auto s = CompareJointTracks(Track(0, 0, 30), Track(4, 0, 30));
  WriteErrorCsv(dir / "e.csv", s);
  WriteErrorPlot(dir / "e.png", s, "test");
  EXPECT_GT(std::filesystem::file_size(dir / "e.csv"), 100u);
  EXPECT_GT(std::filesystem::file_size(dir / "e.png"), 1000u);
}

}  // namespace
}  // namespace umbra::eval
