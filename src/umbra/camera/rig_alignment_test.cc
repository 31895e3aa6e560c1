// Calibration worlds turned, flipped, shifted and scaled, and turned back into umbra's.
#include "umbra/camera/rig_alignment.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

namespace umbra::camera {
namespace {

Camera View(const std::string& name, const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  return Camera::LookAt(name, 640, 480, 520, eye, target, Eigen::Vector3d::UnitZ());
}

// Four cameras 2-2.6 m up in the corners of a 7 x 6 m room, aimed at its middle.
Rig UmbraRig() {
  const Eigen::Vector3d middle(0, 0, 900);
  return Rig({View("cam1", {3500, 3000, 2600}, middle), View("cam2", {-3500, 2800, 2200}, middle),
              View("cam3", {-3300, -3000, 2000}, middle),
              View("cam4", {3400, -2900, 2400}, middle)});
}

// The calibration world of a rig: umbra's = scale * rotation * world + translation.
WorldTransform Rotated(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation,
                       double scale) {
  WorldTransform t;
  t.rotation = rotation;
  t.translation = translation;
  t.scale = scale;
  return t;
}

// `to` maps umbra's world into the calibration's; returns the rig in it.
Rig InWorld(const Rig& rig, const WorldTransform& to) { return TransformRig(rig, to); }

// What the alignment must give back: the same heights and view elevations, the same distances
// between cameras, and the same images.
void ExpectSameRig(const Rig& truth, const RigAlignment& a, double tol_mm = 1e-6) {
  ASSERT_EQ(a.rig.size(), truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i) {
    EXPECT_NEAR(a.rig[i].Centre().z(), truth[i].Centre().z(), tol_mm) << truth[i].name();
    EXPECT_NEAR(a.rig[i].ViewDirection().z(), truth[i].ViewDirection().z(), 1e-9);
    for (std::size_t j = 0; j < truth.size(); ++j)
      EXPECT_NEAR((a.rig[i].Centre() - a.rig[j].Centre()).norm(),
                  (truth[i].Centre() - truth[j].Centre()).norm(), tol_mm);
    EXPECT_TRUE(a.rig[i].CameraMatrix().isApprox(truth[i].CameraMatrix()));
  }
  // A point of umbra's world projects identically through both rigs (up to the rotation about
  // z and the shift along the floor the alignment is free to choose): check the geometry
  // numbers instead.
  EXPECT_EQ(a.geometry.column_cameras, 4);
  EXPECT_GT(a.geometry.column_area_m2, 1.0);
}

TEST(AlignRig, LeavesUmbrasWorldAlone) {
  const Rig rig = UmbraRig();
  const RigAlignment a = AlignRig(rig, {}, "test");
  EXPECT_TRUE(a.transform.rotation.isIdentity(1e-12));
  EXPECT_TRUE(a.transform.translation.isZero(1e-9));
  EXPECT_EQ(a.transform.scale, 1.0);
  EXPECT_TRUE(a.notes.empty());
  EXPECT_TRUE(a.warnings.empty());
  ExpectSameRig(rig, a);
  EXPECT_TRUE(a.rig.IsApprox(rig, 1e-12));
  // The common view is around the room's middle.
  EXPECT_LT(a.geometry.column_centre.head<2>().norm(), 1000);
  EXPECT_NEAR(a.geometry.diameter_mm, (rig[0].Centre() - rig[2].Centre()).norm(), 1e-9);
}

TEST(AlignRig, TurnsAZDownWorldOver) {
  // z down, as OpenCV calibrations from a board seen from above often are.
  const Rig truth = UmbraRig();
  const Eigen::Matrix3d flip = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Rig calib = InWorld(truth, Rotated(flip, Eigen::Vector3d::Zero(), 1.0));
  for (const Camera& c : calib) ASSERT_LT(c.Centre().z(), 0);
  const RigAlignment a = AlignRig(calib, {}, "test");
  ExpectSameRig(truth, a);
  ASSERT_FALSE(a.notes.empty());
  EXPECT_NE(a.notes[0].find("z pointed down"), std::string::npos);
  // x is kept, so the flip is a half turn about x: the original world comes back.
  EXPECT_TRUE(a.rig.IsApprox(truth, 1e-9));
}

TEST(AlignRig, LevelsAndMovesATiltedShiftedWorldInMetresByItsFloor) {
  const Rig truth = UmbraRig();
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  const WorldTransform to = Rotated(r, Eigen::Vector3d(0.3, -1.2, 0.8), 0.001);  // metres
  const Rig calib = InWorld(truth, to);
  // The floor of umbra's world (z = 0) in the calibration's world, e.g. from a board.
  Plane floor;
  floor.normal = r * Eigen::Vector3d::UnitZ();
  floor.offset = -floor.normal.dot(to.Apply(Eigen::Vector3d::Zero()));
  const RigAlignment a = AlignRig(calib, {.floor = floor}, "test");
  EXPECT_NEAR(a.transform.scale, 1000.0, 0);
  ExpectSameRig(truth, a, 1e-6);
  EXPECT_EQ(a.floor_source, "board");
}

TEST(AlignRig, TurnsAYUpWorldByItsFloor) {
  // y up, z towards the viewer (OpenGL-like), and the floor given by a board.
  const Rig truth = UmbraRig();
  const Eigen::Matrix3d y_up =
      Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Rig calib = InWorld(truth, Rotated(y_up, Eigen::Vector3d(0, 0, 0), 1.0));
  for (const Camera& c : calib) ASSERT_GT(c.Centre().y(), 1000);
  const RigAlignment a = AlignRig(calib, {.floor = Plane{Eigen::Vector3d::UnitY(), 0.0}}, "test");
  ExpectSameRig(truth, a);
  ASSERT_FALSE(a.notes.empty());
  EXPECT_NE(a.notes[0].find("+y"), std::string::npos);
}

TEST(AlignRig, TransformMapsPointsAsTheCamerasSeeThem) {
  // A world point and its image in the calibration world must be the transformed point and the
  // same image in umbra's world.
  const Rig truth = UmbraRig();
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(2.5, Eigen::Vector3d(0.3, 1, -0.2).normalized()).toRotationMatrix();
  const Rig calib = InWorld(truth, Rotated(r, Eigen::Vector3d(100, 200, 300), 1.0));
  Plane floor;
  floor.normal = r * Eigen::Vector3d::UnitZ();
  floor.offset = -floor.normal.dot(Eigen::Vector3d(100, 200, 300));
  const RigAlignment a = AlignRig(calib, {.floor = floor}, "test");
  const Eigen::Vector3d p(200, -300, 1000);  // in the calibration's world
  for (std::size_t i = 0; i < calib.size(); ++i)
    EXPECT_LT((calib[i].Project(p) - a.rig[i].Project(a.transform.Apply(p))).norm(), 1e-6);
}

TEST(MeasureRig, WarnsWhenNoColumnIsSeenByThreeCameras) {
  // Two cameras look at the middle; the third looks at a wall.
  const Eigen::Vector3d middle(0, 0, 900);
  const Rig rig({View("a", {3500, 3000, 2600}, middle), View("b", {-3500, 2800, 2200}, middle),
                 View("c", {-3300, -3000, 2000}, {-3300, -9000, 1500})});
  std::vector<std::string> warnings;
  const RigGeometry g = MeasureRig(rig, 1800, "test", &warnings);
  EXPECT_EQ(g.column_cameras, 2);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("seen whole by 3"), std::string::npos);
}

}  // namespace
}  // namespace umbra::camera
