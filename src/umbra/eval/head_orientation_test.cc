#include "umbra/eval/head_orientation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "umbra/util/error.h"

namespace umbra::eval {
namespace {

io::JointTrack Head(double yaw_deg) {
  io::JointTrack t;
  t.names = {"KO", "KO0", "KO00", "KO000"};
  const Eigen::Vector3d head(100, 200, 1600);
  Eigen::Matrix3Xd p(3, 4);
  p.col(0) = Eigen::Vector3d::Zero();
  p.col(1) = Eigen::Vector3d(10, 0, 200);
  p.col(2) = Eigen::Vector3d(80, 32, 90);
  p.col(3) = Eigen::Vector3d(80, -32, 90);
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(yaw_deg * 3.14159265358979323846 / 180, Eigen::Vector3d::UnitZ())
          .toRotationMatrix();
  for (int i = 0; i < 4; ++i) p.col(i) = head + r * p.col(i);
  t.AddFrame(0, 0.0, p);
  return t;
}

TEST(HeadOrientation, AngleOfTheTurn) {
  EXPECT_NEAR(CompareHeadOrientation(Head(0), Head(0)).mean_deg, 0.0, 1e-9);
  EXPECT_NEAR(CompareHeadOrientation(Head(0), Head(35)).mean_deg, 35.0, 1e-9);
  EXPECT_NEAR(CompareHeadOrientation(Head(170), Head(-170)).max_deg, 20.0, 1e-9);
}

TEST(HeadOrientationBadArg, NeedsTheHeadPoints) {
  io::JointTrack no_eyes = Head(0);
  no_eyes.names[2] = "X";
  EXPECT_THROW(CompareHeadOrientation(Head(0), no_eyes), InputError);
}

}  // namespace
}  // namespace umbra::eval
