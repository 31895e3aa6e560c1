// Rigs that make no sense, and board specifications that are not one: each must be refused with
// an InputError saying what is wrong (and what to do), never crash or be accepted silently.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "umbra/camera/board.h"
#include "umbra/camera/board_calibration.h"
#include "umbra/camera/rig_alignment.h"
#include "umbra/testing/shared_data.h"

namespace umbra::camera::rig_alignment_badarg_test {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using umbra::testing::InputErrorOf;

Camera View(const std::string& name, const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
            const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ()) {
  return Camera::LookAt(name, 640, 480, 520, eye, target, up);
}

const Eigen::Vector3d kMiddle(0, 0, 900);

TEST(RigAlignmentBadInput, CamerasOnBothSidesOfTheFloor) {
  const Rig rig({View("cam1", {3500, 3000, 2600}, kMiddle),
                 View("cam2", {-3500, 2800, -2200}, kMiddle),
                 View("cam3", {-3300, -3000, 2000}, kMiddle)});
  EXPECT_THAT(InputErrorOf([&] { AlignRig(rig, {}, "--calibration"); }),
              AllOf(HasSubstr("--calibration"), HasSubstr("both sides"), HasSubstr("cam2"),
                    HasSubstr("--board-video")));
  EXPECT_THAT(InputErrorOf([&] {
                AlignRig(rig, {.floor = Plane{Eigen::Vector3d::UnitZ(), 0.0}}, "--calibration");
              }),
              AllOf(HasSubstr("both sides"), HasSubstr("board")));
}

TEST(RigAlignmentBadInput, CamerasBelowTheFloorLookingDownIntoIt) {
  // Every camera below z = 0 and looking further down: turned over, they look up at a ceiling.
  const Rig rig({View("cam1", {3500, 3000, -2600}, {0, 0, -4000}),
                 View("cam2", {-3500, 2800, -2200}, {0, 0, -4000}),
                 View("cam3", {-3300, -3000, -2000}, {0, 0, -4000})});
  EXPECT_THAT(InputErrorOf([&] { AlignRig(rig, {}, "--calibration"); }),
              AllOf(HasSubstr("look upwards"), HasSubstr("not the floor")));
}

TEST(RigAlignmentBadInput, NoCommonFieldOfView) {
  // Three cameras in a row, each looking away from the others.
  const Rig rig({View("cam1", {0, 0, 2000}, {6000, 0, 1000}),
                 View("cam2", {0, 500, 2000}, {-6000, 500, 1000}),
                 View("cam3", {0, 1000, 2000}, {0, 9000, 1000})});
  EXPECT_THAT(InputErrorOf([&] { AlignRig(rig, {}, "--calibration"); }),
              AllOf(HasSubstr("no common field of view"), HasSubstr("two cameras")));
}

TEST(RigAlignmentBadInput, ImplausibleMetricScale) {
  // Read as mm: cameras 15 m up, 180 m apart (a calibration in cm read as mm is 10x too large).
  const Eigen::Vector3d far_middle(0, 0, 9000);
  const Rig huge({View("cam1", {90000, 0, 15000}, far_middle),
                  View("cam2", {-90000, 0, 15000}, far_middle),
                  View("cam3", {0, 90000, 15000}, far_middle)});
  EXPECT_THAT(InputErrorOf([&] { AlignRig(huge, {}, "--calibration"); }),
              AllOf(HasSubstr("above the floor"), HasSubstr("mm")));
  // 300 mm across at 150 mm height: a toy, or a calibration in decimetres.
  const Eigen::Vector3d tiny_middle(0, 0, 60);
  const Rig tiny({View("cam1", {150, 0, 150}, tiny_middle),
                  View("cam2", {-150, 0, 150}, tiny_middle),
                  View("cam3", {0, 150, 150}, tiny_middle)});
  EXPECT_THAT(InputErrorOf([&] { AlignRig(tiny, {}, "--calibration"); }),
              AllOf(HasSubstr("apart"), HasSubstr("0.5-30 m")));
}

TEST(RigAlignmentBadInput, OneCameraIsNoRig) {
  const Rig rig({View("cam1", {3500, 3000, 2600}, kMiddle)});
  EXPECT_THAT(InputErrorOf([&] { AlignRig(rig, {}, "--calibration"); }),
              HasSubstr("at least two cameras"));
}

TEST(BoardBadInput, SpecificationsThatAreNotABoard) {
  for (const char* bad :
       {"8x6", "8x6:", "0x6:115", "8x1:115", "8x6:0", "8x6:-115", "8x6:115mm", "x6:115", "8y6:115",
        "8x6x4:115", ":115", "", "eightxsix:115", "8x6:nan", "8x6:inf", "1000x6:115"}) {
    const std::string error = InputErrorOf([&] { ParseBoardSpec(bad, "--board"); });
    EXPECT_THAT(error, HasSubstr("--board")) << bad;
  }
  EXPECT_THAT(InputErrorOf([&] { ParseBoardSpec("8x6", "--board"); }),
              AllOf(HasSubstr("COLSxROWS:SQUARE"), HasSubstr("8x6:115")));
  EXPECT_THAT(InputErrorOf([&] { ParseBoardSpec("0x6:115", "--board"); }),
              HasSubstr("at least 2x2"));
}

TEST(BoardBadInput, TooFewViewsForIntrinsics) {
  const BoardSpec spec{4, 3, 10};
  std::vector<Eigen::Vector2d> c;
  for (int k = 0; k < spec.num_corners(); ++k)
    c.emplace_back(100 + 10 * (k % 4), 50 + 10 * (k / 4));
  EXPECT_THAT(InputErrorOf([&] {
                CalibrateIntrinsics({c, c}, spec, 640, 480, "cam", "clip.avi");
              }),
              AllOf(HasSubstr("clip.avi"), HasSubstr("at least 3 views")));
}

TEST(BoardBadInput, TheBoardSeenByOneCameraCannotBeTriangulated) {
  const BoardSpec spec{8, 6, 115};
  const Rig rig(
      {View("cam1", {3500, 3000, 2600}, kMiddle), View("cam2", {-3500, 2800, 2200}, kMiddle)});
  std::vector<Eigen::Vector2d> c;
  for (const auto& p : BoardObjectPoints(spec)) c.push_back(rig[0].Project(p));
  EXPECT_THAT(InputErrorOf([&] {
                TriangulateBoard(rig, {c, {}}, spec, "--board-video");
              }),
              AllOf(HasSubstr("--board-video"), HasSubstr("1 camera"), HasSubstr("cam1")));
}

TEST(BoardBadInput, BoardRaysMissingTheFloor) {
  // A camera looking up at the sky: z = 0 is behind it, so the board cannot lie there.
  const BoardSpec spec{8, 6, 115};
  const Camera up = View("cam1", {0, 0, 1500}, {0, 5000, 4000});
  std::vector<Eigen::Vector2d> c;
  for (int k = 0; k < spec.num_corners(); ++k) c.emplace_back(300 + 5 * (k % 8), 100 + 5 * (k / 8));
  EXPECT_THAT(InputErrorOf([&] { CheckBoardOnFloor(up, c, spec, "cam1.xml"); }),
              AllOf(HasSubstr("cam1.xml"), HasSubstr("z = 0")));
}

}  // namespace
}  // namespace umbra::camera::rig_alignment_badarg_test
