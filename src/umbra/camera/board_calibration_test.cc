// Calibration from boards: intrinsics from rendered views of a moving board, extrinsics and
// scale checks from a board on the floor, triangulation by a rig.
#include "umbra/camera/board_calibration.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/videoio.hpp>
#include <random>

#include "umbra/camera/calibration_io.h"
#include "umbra/camera/rig_alignment.h"
#include "umbra/testing/board_images.h"
#include "umbra/testing/shared_data.h"

namespace umbra::camera {
namespace {

using umbra::testing::InputErrorOf;
using umbra::testing::RenderBoard;
using umbra::testing::SharedData;
using umbra::testing::TrueCorners;

Camera View(const std::string& name, int w, int h, double f, const Eigen::Vector3d& eye,
            const Eigen::Vector3d& target, const Distortion& d = {}) {
  const Camera c = Camera::LookAt(name, w, h, f, eye, target, Eigen::Vector3d::UnitZ());
  return Camera(name, w, h, c.CameraMatrix(), d, c.rotation(), c.translation());
}

// A rig around a board on the floor of umbra's world: four cameras 4-5 m out, 1.5-2.5 m up.
Rig StudioRig() {
  std::vector<Camera> cams;
  const Eigen::Vector3d target(400, 290, 600);
  cams.push_back(View("cam1", 644, 486, 500, {-3000, 3000, 2200}, target));
  cams.push_back(View("cam2", 644, 486, 500, {3800, 3200, 1600}, target));
  cams.push_back(View("cam3", 644, 486, 500, {4000, -2500, 2500}, target));
  cams.push_back(View("cam4", 644, 486, 500, {-3500, -2800, 1500}, target));
  return Rig(std::move(cams));
}

TEST(CalibrateIntrinsics, RecoversTheCameraFromRenderedViews) {
  // A 640x480 camera with barrel distortion sees a 9x6 board of 30 mm squares at 30 poses:
  // 0.4-0.9 m away, tilted up to 40 degrees, all over the image.
  const BoardSpec spec{9, 6, 30};
  const Distortion truth_d{-0.25, 0.08, 0.0, 0.0, 0.0};
  Eigen::Matrix3d k;
  k << 610, 0, 323, 0, 605, 236, 0, 0, 1;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<std::vector<Eigen::Vector2d>> views;
  for (int v = 0; v < 24; ++v) {
    // The board's pose in the camera: a rotation of up to 40 deg about a random axis in the
    // board plane, the board centre somewhere in the view.
    const double distance = 650 + 250 * u(rng);
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), 0.2 * u(rng)).normalized();
    const Eigen::Matrix3d r = Eigen::AngleAxisd(0.7 * u(rng), axis).toRotationMatrix() *
                              Eigen::AngleAxisd(0.3 * u(rng), Eigen::Vector3d::UnitZ());
    const Eigen::Vector3d centre_board(4 * spec.square_mm, 2.5 * spec.square_mm, 0);
    const Eigen::Vector3d centre_cam(0.25 * distance * u(rng), 0.18 * distance * u(rng), distance);
    const Camera cam("cam", 640, 480, k, truth_d, r, centre_cam - r * centre_board);
    if (!cam.InFront({0, 0, 0})) continue;
    // Squares of 20-60 px need no supersampling.
    const auto d = DetectBoard(
        RenderBoard(cam, spec, {.supersample = 1, .seed = static_cast<unsigned>(v + 1)}), spec);
    if (d) views.push_back(d->corners);
  }
  ASSERT_GE(views.size(), 18u);
  const IntrinsicsCalibration cal =
      CalibrateIntrinsics(views, spec, 640, 480, "cam", "test", {.max_views = 15});
  EXPECT_EQ(cal.views.size(), 15u);
  // Corner noise of a few hundredths of a pixel (the RMS) gives standard deviations of a
  // fraction of a pixel for fx, fy, cx, cy; the rendering adds its own small bias, so allow 5
  // standard deviations and at least 1 px.
  EXPECT_LT(cal.rms_px, 0.15);
  ASSERT_GE(cal.std_dev.size(), 4u);
  const Camera& c = cal.camera;
  const double truth[4] = {610, 605, 323, 236};
  const double got[4] = {c.fx(), c.fy(), c.cx(), c.cy()};
  for (int i = 0; i < 4; ++i)
    EXPECT_NEAR(got[i], truth[i], std::max(1.0, 5 * cal.std_dev[i])) << "parameter " << i;
  EXPECT_NEAR(c.distortion().k1, truth_d.k1, 0.02);
  // The model maps the image like the truth, to within what the principal point's spread
  // allows (k2 and k3 trade off against each other; the mapping they give is what counts).
  const double pixel_tolerance = std::max(0.5, 5 * std::max(cal.std_dev[2], cal.std_dev[3]));
  const Camera truth_cam("cam", 640, 480, k, truth_d, Eigen::Matrix3d::Identity(),
                         Eigen::Vector3d::Zero());
  for (const Eigen::Vector2d& px : {Eigen::Vector2d(20, 20), Eigen::Vector2d(620, 460),
                                    Eigen::Vector2d(320, 240), Eigen::Vector2d(600, 30)}) {
    const Eigen::Vector2d n = truth_cam.Undistort(px);
    EXPECT_LT((c.Distort(n) - px).norm(), pixel_tolerance) << px.transpose();
  }
}

TEST(SelectSpreadViews, PrefersDifferentViewsOverRepeats) {
  const BoardSpec spec{4, 3, 10};
  auto board_at = [&](double x, double y, double size) {
    std::vector<Eigen::Vector2d> c;
    for (int j = 0; j < spec.rows; ++j)
      for (int i = 0; i < spec.cols; ++i) c.emplace_back(x + i * size, y + j * size);
    return c;
  };
  std::vector<std::vector<Eigen::Vector2d>> views;
  for (int k = 0; k < 10; ++k) views.push_back(board_at(300, 200, 20));  // the same view again
  views.push_back(board_at(10, 10, 20));
  views.push_back(board_at(500, 380, 20));
  views.push_back(board_at(10, 380, 30));
  const auto chosen = SelectSpreadViews(views, spec, 640, 480, 4);
  ASSERT_EQ(chosen.size(), 4u);
  int repeats = 0;
  for (int i : chosen) repeats += i < 10;
  EXPECT_EQ(repeats, 1);
}

TEST(CameraOnFloorBoard, PlacesTheCameraInTheBoardsWorld) {
  const BoardSpec spec{8, 6, 115};
  const Rig rig = StudioRig();
  for (const Camera& cam : rig) {
    const FloorBoardCamera fb = CameraOnFloorBoard(cam, TrueCorners(cam, spec), spec);
    EXPECT_LT((fb.camera.Centre() - cam.Centre()).norm(), 1e-6) << cam.name();
    EXPECT_LT(fb.pose.rms_px, 1e-6);
  }
}

TEST(CheckBoardOnFloor, MeasuresTheScaleOfAScaledCalibration) {
  const BoardSpec spec{8, 6, 115};
  const Camera cam = StudioRig()[1];
  const auto corners = TrueCorners(cam, spec);
  const FloorBoardCheck ok = CheckBoardOnFloor(cam, corners, spec, "test");
  EXPECT_NEAR(ok.scale_error, 0.0, 1e-9);
  EXPECT_NEAR(ok.square_min_mm, 115, 1e-6);
  EXPECT_NEAR(ok.tilt_deg, 0.0, 1e-4);
  EXPECT_LT(ok.reprojection_rms_px, 1e-6);
  // The same images explained by a world 30 % larger: the squares measure 30 % larger.
  WorldTransform grow;
  grow.scale = 1.3;
  const FloorBoardCheck big = CheckBoardOnFloor(TransformCamera(cam, grow), corners, spec, "test");
  EXPECT_NEAR(big.scale_error, 0.3, 1e-9);
  EXPECT_NEAR(big.camera_centre.z(), 1.3 * cam.Centre().z(), 1e-6);
  // A true-size board laid onto the measured points no longer reprojects onto the corners.
  EXPECT_GT(big.reprojection_rms_px, 5.0);
}

TEST(TriangulateBoard, FindsTheBoardInEveryCameraWhateverItsLabelling) {
  const BoardSpec spec{8, 6, 115};
  const Rig rig = StudioRig();
  std::vector<std::vector<Eigen::Vector2d>> corners;
  const BoardRelabel labels[] = {BoardRelabel::kIdentity, BoardRelabel::kHalfTurn,
                                 BoardRelabel::kMirrorI, BoardRelabel::kMirrorJ};
  for (std::size_t i = 0; i < rig.size(); ++i)
    corners.push_back(Relabel(TrueCorners(rig[i], spec), spec, labels[i]));
  corners[2].clear();  // cam3 did not find it
  const TriangulatedBoard t = TriangulateBoard(rig, corners, spec, "test");
  EXPECT_EQ(t.cameras, (std::vector<int>{0, 1, 3}));
  EXPECT_EQ(t.relabel[1], BoardRelabel::kHalfTurn);  // relative to cam1, an involution
  EXPECT_EQ(t.relabel[2], BoardRelabel::kMirrorJ);
  EXPECT_NEAR(t.square_mean, 115, 1e-6);
  EXPECT_NEAR(t.square_max, 115, 1e-6);
  EXPECT_NEAR(std::abs(t.normal.z()), 1.0, 1e-9);
  EXPECT_GT(t.normal.z(), 0);  // towards the cameras
  EXPECT_NEAR(t.offset, 0.0, 1e-6);
  for (double e : t.camera_rms_px) EXPECT_LT(e, 1e-6);
  // In a world of metres, turned over: the same board, in that world's units.
  WorldTransform to_metres;
  to_metres.rotation = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  to_metres.scale = 0.001;
  const TriangulatedBoard m = TriangulateBoard(TransformRig(rig, to_metres), corners, spec, "test");
  EXPECT_NEAR(m.square_mean, 0.115, 1e-9);
  EXPECT_NEAR(m.normal.z(), -1.0, 1e-9);
}

TEST(AgreeWithReference, ResolvesTheHalfTurnOfASymmetricBoard) {
  const BoardSpec spec{8, 6, 115};  // looks the same after a half turn
  const Rig rig = StudioRig();
  std::vector<std::vector<Eigen::Vector2d>> corners;
  for (std::size_t i = 0; i < rig.size(); ++i)
    corners.push_back(Relabel(TrueCorners(rig[i], spec), spec,
                              i % 2 ? BoardRelabel::kHalfTurn : BoardRelabel::kIdentity));
  // A reference in another world (turned, shifted, 30 % too large) still tells the labelling.
  WorldTransform other;
  other.rotation = Eigen::AngleAxisd(2.0, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  other.translation = Eigen::Vector3d(500, -2000, 300);
  other.scale = 1.3;
  const auto agreed = AgreeWithReference(TransformRig(rig, other), corners, spec, "test");
  for (std::size_t i = 0; i < rig.size(); ++i)
    EXPECT_EQ(agreed[i], TrueCorners(rig[i], spec)) << rig[i].name();
}

TEST(MergeStillBoard, AveragesAndRefusesAMovingBoard) {
  const BoardSpec spec{4, 3, 10};
  std::vector<Eigen::Vector2d> a;
  for (int k = 0; k < spec.num_corners(); ++k)
    a.emplace_back(100 + 10 * (k % 4), 50 + 10 * (k / 4));
  std::vector<Eigen::Vector2d> b = Relabel(a, spec, BoardRelabel::kHalfTurn);
  for (auto& p : b) p += Eigen::Vector2d(0.2, 0);
  const StillBoard still = MergeStillBoard({a, b}, spec, "clip");
  EXPECT_EQ(still.detections, 2);
  EXPECT_NEAR(still.corners[0].x(), 100.1, 1e-12);
  EXPECT_NEAR(still.motion_px, 0.1, 1e-12);
  std::vector<Eigen::Vector2d> moved = a;
  for (auto& p : moved) p += Eigen::Vector2d(6, 0);
  EXPECT_NE(InputErrorOf([&] {
              MergeStillBoard({a, moved}, spec, "clip.avi");
            }).find("move"),
            std::string::npos);
  EXPECT_NE(InputErrorOf([&] { MergeStillBoard({}, spec, "clip.avi"); }).find("not found"),
            std::string::npos);
}

// uu-seated: the board on the floor measured through the shipped calibrations.
struct UuBoard {
  std::vector<Eigen::Vector2d> corners;
  Camera config, alt;
};
std::optional<UuBoard> LoadUu(int i) {
  const std::string dir = "real/uu-seated/cam" + std::to_string(i) + "/";
  const auto clip = SharedData(dir + "checkerboard.avi");
  if (!std::filesystem::exists(clip)) return std::nullopt;
  const BoardSpec spec = ParseBoardSpec("8x6:115");
  cv::VideoCapture video(clip.string());
  std::vector<std::vector<Eigen::Vector2d>> found;
  cv::Mat frame;
  for (int f = 0; video.read(frame); ++f)
    if (f % 60 == 0)
      if (auto d = DetectBoard(frame, spec)) found.push_back(d->corners);
  const std::string name = "cam" + std::to_string(i);
  return UuBoard{
      MergeStillBoard(found, spec, clip.string()).corners,
      ReadOpenCvCalibration(SharedData(dir + "config.xml"), ImageSize{644, 486}, name),
      ReadOpenCvCalibration(SharedData(dir + "config_alt.xml"), ImageSize{644, 486}, name)};
}

TEST(CheckBoardOnFloor, ShippedCalibrationPassesAndTheAlternativeIsFlagged) {
  const BoardSpec spec = ParseBoardSpec("8x6:115");
  for (int i = 1; i <= 4; ++i) {
    const auto uu = LoadUu(i);
    if (!uu) GTEST_SKIP() << "missing uu-seated";
    const FloorBoardCheck good = CheckBoardOnFloor(uu->config, uu->corners, spec, "config.xml");
    EXPECT_LT(std::abs(good.scale_error), 0.05) << "cam" << i;  // the check's tolerance
    EXPECT_LT(good.tilt_deg, 3.0);
    EXPECT_LT(good.reprojection_rms_px, 2.0);  // the data's README: about 2 px
    EXPECT_GT(good.camera_centre.z(), 0);
    const FloorBoardCheck alt = CheckBoardOnFloor(uu->alt, uu->corners, spec, "config_alt.xml");
    EXPECT_GT(std::abs(alt.scale_error), 0.2) << "cam" << i;  // 20-40 % off (data README)
    EXPECT_LT(alt.camera_centre.z(), 0);                      // its z points down
  }
}

TEST(CameraOnFloorBoard, UuSeatedCamerasLandNearTheShippedCalibration) {
  // The shipped config.xml's world is the board's (z its normal, origin at a corner). The board
  // 8x6 looks the same after a half turn, so each camera's corner 0 is either of two; the
  // shipped calibration tells which. Centres agree to 5-16 cm: with ~1 px corner noise, a
  // board a few pixels tall 4-5 m away places a camera to +-2-5 cm (one sigma), and the
  // calibration itself reprojects its board to about 2 px (data README). 25 cm bounds it.
  const BoardSpec spec = ParseBoardSpec("8x6:115");
  std::vector<std::vector<Eigen::Vector2d>> corners;
  std::vector<Camera> config;
  for (int i = 1; i <= 4; ++i) {
    const auto uu = LoadUu(i);
    if (!uu) GTEST_SKIP() << "missing uu-seated";
    corners.push_back(CameraOnFloorBoard(uu->config, uu->corners, spec).pose.corners);
    config.push_back(uu->config);
  }
  const auto agreed = AgreeWithReference(Rig(config), corners, spec, "config.xml");
  std::vector<Eigen::Vector3d> centres;
  for (int i = 0; i < 4; ++i)
    centres.push_back(CameraOnFloorBoard(config[i], agreed[i], spec).camera.Centre());
  // Corner 0 of the first camera may be the shipped world's far corner: a half turn about the
  // board's centre.
  const Eigen::Vector3d far(7 * 115.0, 5 * 115.0, 0);
  auto turned = [&](const Eigen::Vector3d& c) {
    return Eigen::Vector3d(far.x() - c.x(), far.y() - c.y(), c.z());
  };
  double straight = 0, half = 0;
  for (int i = 0; i < 4; ++i) {
    straight += (centres[i] - config[i].Centre()).norm();
    half += (turned(centres[i]) - config[i].Centre()).norm();
  }
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d c = half < straight ? turned(centres[i]) : centres[i];
    EXPECT_LT((c - config[i].Centre()).norm(), 250.0) << "cam" << i + 1;
  }
}

}  // namespace
}  // namespace umbra::camera
