#include "umbra/observe/pyramid.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "umbra/util/error.h"

namespace umbra::observe {
namespace {

camera::Camera Distorted(int width, int height, const std::string& name = "c") {
  Eigen::Matrix3d k;
  k << 400.0, 0, 191.3, 0, 410.0, 140.7, 0, 0, 1;
  camera::Distortion d;
  d.k1 = -0.2;
  d.k2 = 0.05;
  d.p1 = 1e-3;
  d.p2 = -5e-4;
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1, 0.1).normalized()).toRotationMatrix();
  return camera::Camera(name, width, height, k, d, r, Eigen::Vector3d(100, -200, 4000));
}

TEST(PyramidTest, HalfCameraProjectsToTheCoveringHalfPixel) {
  const camera::Camera full = Distorted(384, 288);
  const camera::Camera half = HalfCamera(full);
  EXPECT_EQ(half.width(), 192);
  EXPECT_EQ(half.height(), 144);
  EXPECT_EQ(HalfCamera(Distorted(385, 289)).width(), 192);  // the odd column is dropped
  // Full pixels 2X and 2X + 1 make up half pixel X: u_half = (u + 0.5) / 2 - 0.5, exactly.
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(300, 900, -200),
                                   Eigen::Vector3d(-700, -100, 500)}) {
    const Eigen::Vector2d u = full.Project(p), h = half.Project(p);
    EXPECT_NEAR(h.x(), (u.x() + 0.5) / 2 - 0.5, 1e-9);
    EXPECT_NEAR(h.y(), (u.y() + 0.5) / 2 - 0.5, 1e-9);
    EXPECT_EQ(full.InImage(u), half.InImage(h)) << "image edges map onto each other";
  }
  const camera::Rig rig({full, Distorted(640, 480, "d")});
  const camera::Rig halves = HalfRig(rig);
  ASSERT_EQ(halves.size(), 2u);
  EXPECT_EQ(halves[1].width(), 320);
}

TEST(PyramidTest, HalfMaskSetsPixelsWithEnoughOfTheirFour) {
  image::Mask m(5, 4);  // the odd column is dropped
  m.Fill(0, 0, 1);      // block (0, 0): 1 of 4
  m.Fill(0, 2, 4);      // block (1, 0): 2 of 4
  m.Fill(2, 0, 2);      // block (0, 1): 3 of 4
  m.Fill(3, 1, 2);
  m.Fill(2, 2, 5);  // block (1, 1): 4 of 4, and the dropped column
  m.Fill(3, 2, 4);
  const image::Mask h = HalfMask(m);
  ASSERT_EQ(h.width(), 2);
  ASSERT_EQ(h.height(), 2);
  EXPECT_FALSE(h.Get(0, 0));
  EXPECT_TRUE(h.Get(1, 0));
  EXPECT_TRUE(h.Get(0, 1));
  EXPECT_TRUE(h.Get(1, 1));
  EXPECT_TRUE(HalfMask(m, 1).Get(0, 0));
  EXPECT_FALSE(HalfMask(m, 3).Get(1, 0));
  EXPECT_TRUE(HalfMask(m, 3).Get(0, 1));
  EXPECT_FALSE(HalfMask(m, 4).Get(0, 1));
  EXPECT_EQ(HalfMask(m, 4).Count(), 1);
  // A full mask halves to a full mask; an empty one to an empty one.
  EXPECT_EQ(HalfMask(image::Mask::Full(8, 6)), image::Mask::Full(4, 3));
  EXPECT_TRUE(HalfMask(image::Mask(8, 6)).None());
}

}  // namespace
}  // namespace umbra::observe
