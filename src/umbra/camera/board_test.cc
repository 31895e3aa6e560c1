// Board detection and board poses on rendered views through known cameras.
#include "umbra/camera/board.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/videoio.hpp>

#include "umbra/camera/calibration_io.h"
#include "umbra/testing/board_images.h"
#include "umbra/testing/shared_data.h"

namespace umbra::camera {
namespace {

using umbra::testing::RenderBoard;
using umbra::testing::TrueCorners;

double MeanError(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b) {
  double sum = 0;
  for (std::size_t i = 0; i < a.size(); ++i) sum += (a[i] - b[i]).norm();
  return sum / a.size();
}

// The detection's corners in the true corners' labelling (any of the four relabellings).
std::vector<Eigen::Vector2d> Matched(const std::vector<Eigen::Vector2d>& found,
                                     const std::vector<Eigen::Vector2d>& truth,
                                     const BoardSpec& spec) {
  std::vector<Eigen::Vector2d> best;
  double best_error = 1e300;
  for (BoardRelabel how : {BoardRelabel::kIdentity, BoardRelabel::kHalfTurn, BoardRelabel::kMirrorI,
                           BoardRelabel::kMirrorJ}) {
    auto r = Relabel(found, spec, how);
    const double e = MeanError(r, truth);
    if (e < best_error) best_error = e, best = r;
  }
  return best;
}

// A camera at `eye` looking at `target` with z up (board frame = world).
Camera View(int w, int h, double f, const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
            const Distortion& d = {}) {
  const Camera c = Camera::LookAt("cam", w, h, f, eye, target, Eigen::Vector3d::UnitZ());
  return Camera("cam", w, h, c.CameraMatrix(), d, c.rotation(), c.translation());
}

TEST(BoardSpec, Parses) {
  const BoardSpec s = ParseBoardSpec("8x6:115");
  EXPECT_EQ(s.cols, 8);
  EXPECT_EQ(s.rows, 6);
  EXPECT_DOUBLE_EQ(s.square_mm, 115);
  EXPECT_EQ(ToString(s), "8x6:115");
  EXPECT_DOUBLE_EQ(ParseBoardSpec("9x6:24.5").square_mm, 24.5);
  // A half turn changes a square's colour parity by cols + rows.
  EXPECT_TRUE(s.HalfTurnSymmetric());
  EXPECT_FALSE(ParseBoardSpec("9x6:20").HalfTurnSymmetric());
  EXPECT_TRUE(ParseBoardSpec("7x5:20").HalfTurnSymmetric());
}

TEST(BoardSpec, RelabelsAreInvolutionsAndHalfTurnIsBothMirrors) {
  const BoardSpec s{4, 3, 10};
  std::vector<Eigen::Vector2d> c;
  for (int k = 0; k < s.num_corners(); ++k) c.emplace_back(k, -k);
  for (BoardRelabel how : {BoardRelabel::kHalfTurn, BoardRelabel::kMirrorI, BoardRelabel::kMirrorJ})
    EXPECT_EQ(Relabel(Relabel(c, s, how), s, how), c);
  EXPECT_EQ(Relabel(Relabel(c, s, BoardRelabel::kMirrorI), s, BoardRelabel::kMirrorJ),
            Relabel(c, s, BoardRelabel::kHalfTurn));
  EXPECT_EQ(Relabel(c, s, BoardRelabel::kHalfTurn)[0], c.back());
}

TEST(DetectBoard, FindsAFrontalBoardToSubPixel) {
  const BoardSpec spec{9, 6, 30};
  const Camera cam = View(640, 480, 600, {120, 90, 700}, {120, 75, 0});
  const cv::Mat image = RenderBoard(cam, spec);
  const auto d = DetectBoard(image, spec);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->method, "opencv");
  // Sub-pixel: the saddle points of 40 px squares under 2 grey levels of noise are found to a
  // few hundredths of a pixel; 0.15 leaves room for the rendering's resampling.
  EXPECT_LT(MeanError(Matched(d->corners, TrueCorners(cam, spec), spec), TrueCorners(cam, spec)),
            0.15);
}

TEST(DetectBoard, FindsASmallBoardLyingOnTheFloorFarAway) {
  // As a studio camera sees a board on the floor: 4.5 m away, 1.4 m up, squares 115 mm, a lens
  // with strong barrel distortion. The squares are 4-5 px tall.
  const BoardSpec spec{8, 6, 115};
  const Distortion barrel{-0.39, 0.25, 0.0, 0.0, -0.1};
  for (const Eigen::Vector3d& eye :
       {Eigen::Vector3d(-3600, 2900, 1400), Eigen::Vector3d(4300, -1200, 1500)}) {
    const Camera cam = View(644, 486, 492, eye, {400, 290, 0}, barrel);
    const cv::Mat image = RenderBoard(cam, spec, {.blur_px = 1.0});
    const auto d = DetectBoard(image, spec);
    ASSERT_TRUE(d) << "eye " << eye.transpose();
    const auto truth = TrueCorners(cam, spec);
    // Corner spacing across the foreshortened direction is ~4 px; a quarter pixel on average.
    EXPECT_LT(MeanError(Matched(d->corners, truth, spec), truth), 0.35) << d->method;
  }
}

TEST(DetectBoard, FindsNothingInAnEmptyImage) {
  const cv::Mat floor(480, 640, CV_8UC3, cv::Scalar(90, 90, 90));
  EXPECT_FALSE(DetectBoard(floor, ParseBoardSpec("8x6:115")));
  EXPECT_FALSE(DetectBoard(cv::Mat(), ParseBoardSpec("8x6:115")));
}

TEST(DetectBoard, AsymmetricBoardsStartAtTheSameCornerFromEverySide) {
  // 9x6: a half turn swaps the colours, so corner 0 is the one next to the black outer square,
  // whichever side the camera looks from.
  const BoardSpec spec{9, 6, 30};
  for (const Eigen::Vector3d& eye :
       {Eigen::Vector3d(120, -500, 600), Eigen::Vector3d(120, 650, 600),
        Eigen::Vector3d(-500, 75, 650), Eigen::Vector3d(700, 75, 600)}) {
    const Camera cam = View(640, 480, 600, eye, {120, 75, 0});
    const auto d = DetectBoard(RenderBoard(cam, spec), spec);
    ASSERT_TRUE(d);
    const BoardPose pose = EstimateBoardPose(cam, d->corners, spec);
    EXPECT_LT(MeanError(pose.corners, TrueCorners(cam, spec)), 0.3) << eye.transpose();
  }
}

TEST(EstimateBoardPose, RecoversThePoseAndLooksFromAbove) {
  const BoardSpec spec{8, 6, 115};
  const Camera cam = View(644, 486, 492, {-2500, 2000, 1500}, {400, 290, 0});
  const auto truth = TrueCorners(cam, spec);
  for (BoardRelabel how : {BoardRelabel::kIdentity, BoardRelabel::kMirrorI, BoardRelabel::kMirrorJ,
                           BoardRelabel::kHalfTurn}) {
    const BoardPose pose = EstimateBoardPose(cam, Relabel(truth, spec, how), spec);
    EXPECT_LT(pose.rms_px, 1e-6);
    // The camera is on the board's +z side, whatever the labelling.
    const Eigen::Vector3d centre = -pose.rotation.transpose() * pose.translation;
    EXPECT_NEAR(centre.z(), 1500, 1e-3);
    EXPECT_NEAR(pose.rotation.determinant(), 1.0, 1e-12);
    if (how == BoardRelabel::kIdentity || how == BoardRelabel::kHalfTurn) {
      EXPECT_EQ(pose.relabel, BoardRelabel::kIdentity);
    } else {
      EXPECT_NE(pose.relabel, BoardRelabel::kIdentity);
    }
  }
  const BoardPose pose = EstimateBoardPose(cam, truth, spec);
  EXPECT_TRUE(pose.rotation.isApprox(cam.rotation(), 1e-9));
  EXPECT_TRUE(pose.translation.isApprox(cam.translation(), 1e-9));
}

TEST(DetectBoard, FindsTheBoardOfEveryUuSeatedCamera) {
  // The shipped calibration reprojects its board to about 1-2 px (data README); the detection
  // must agree with it to that.
  const BoardSpec spec = ParseBoardSpec("8x6:115");
  for (int i = 1; i <= 4; ++i) {
    const std::string dir = "real/uu-seated/cam" + std::to_string(i) + "/";
    const auto clip = umbra::testing::SharedData(dir + "checkerboard.avi");
    UMBRA_REQUIRE_FILE(clip);
    cv::VideoCapture video(clip.string());
    cv::Mat frame;
    ASSERT_TRUE(video.read(frame));
    const auto d = DetectBoard(frame, spec);
    ASSERT_TRUE(d) << clip;
    const Camera cal =
        ReadOpenCvCalibration(umbra::testing::SharedData(dir + "config.xml"), ImageSize{644, 486});
    const auto expected = TrueCorners(cal, spec);
    EXPECT_LT(MeanError(Matched(d->corners, expected, spec), expected), 2.0) << clip;
  }
}

}  // namespace
}  // namespace umbra::camera
