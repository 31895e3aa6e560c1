// umbra capture new refuses what cannot make a capture, saying what is wrong and what to do.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "umbra/camera/calibration_io.h"
#include "umbra/io/capture_builder.h"
#include "umbra/testing/shared_data.h"

namespace umbra::io::capture_builder_badarg_test {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;
using umbra::testing::InputErrorOf;

constexpr int kW = 160, kH = 120;

camera::Camera View(const std::string& name, const Eigen::Vector3d& eye,
                    const Eigen::Vector3d& target = {0, 0, 900}) {
  return camera::Camera::LookAt(name, kW, kH, 130, eye, target, Eigen::Vector3d::UnitZ());
}

// rec/<cam>/%04d.png (3 frames) and calib/<cam>.xml for `rig`, in a fresh folder.
fs::path Recording(const std::string& name, const camera::Rig& rig, int frames = 3) {
  const fs::path dir = testing::ScratchDir("capture_new_bad_" + name);
  for (const camera::Camera& cam : rig) {
    fs::create_directories(dir / "calib");
    camera::WriteOpenCvCalibration(dir / "calib" / (cam.name() + ".xml"), cam);
    fs::create_directories(dir / "rec" / cam.name());
    for (int f = 0; f < frames; ++f)
      cv::imwrite((dir / "rec" / cam.name() / FormatFramePath("%04d.png", f)).string(),
                  cv::Mat(kH, kW, CV_8U, cv::Scalar(f)));
  }
  return dir;
}

camera::Rig GoodRig() {
  return camera::Rig({View("cam1", {3500, 3000, 2600}), View("cam2", {-3500, 2800, 2200}),
                      View("cam3", {-3300, -3000, 2000})});
}

CaptureNewOptions Options(const fs::path& dir) {
  CaptureNewOptions o;
  o.video = (dir / "rec/{cam}/%04d.png").string();
  o.calibration = (dir / "calib/{cam}.xml").string();
  o.fps = 25;
  return o;
}

void WriteVideo(const fs::path& path, double fps, int frames) {
  cv::VideoWriter video(path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps,
                        cv::Size(kW, kH), true);
  ASSERT_TRUE(video.isOpened());
  for (int f = 0; f < frames; ++f) video.write(cv::Mat(kH, kW, CV_8UC3, cv::Scalar::all(10 * f)));
}

TEST(CaptureNewBadArg, MissingVideos) {
  const fs::path dir = Recording("missing", GoodRig());
  CaptureNewOptions o = Options(dir);
  o.video = (dir / "nothing/{cam}/video.avi").string();
  EXPECT_THAT(InputErrorOf([&] { BuildCapture(o); }),
              AllOf(HasSubstr("--video"), HasSubstr("folder not found"), HasSubstr("nothing")));
  o.video = (dir / "rec/{cam}/video.avi").string();
  EXPECT_THAT(InputErrorOf([&] { BuildCapture(o); }),
              AllOf(HasSubstr("--video"), HasSubstr("no camera found")));
  o.cameras = {"cam1", "cam2", "cam3"};
  EXPECT_THAT(
      InputErrorOf([&] { BuildCapture(o); }),
      AllOf(HasSubstr("--video"), HasSubstr("file not found"), HasSubstr("cam1/video.avi")));
  o = Options(dir);
  o.video.clear();
  EXPECT_THAT(InputErrorOf([&] { BuildCapture(o); }),
              AllOf(HasSubstr("--video"), HasSubstr("missing")));
}

TEST(CaptureNewBadArg, PatternWithoutCamForSeveralCameras) {
  const fs::path dir = Recording("no_cam", GoodRig());
  CaptureNewOptions o = Options(dir);
  o.video = (dir / "rec/cam1/%04d.png").string();
  EXPECT_THAT(InputErrorOf([&] { BuildCapture(o); }),
              AllOf(HasSubstr("--video"), HasSubstr("no {cam}"), HasSubstr("--cameras")));
  o.cameras = {"cam1", "cam2"};
  EXPECT_THAT(InputErrorOf([&] { BuildCapture(o); }),
              AllOf(HasSubstr("--video"), HasSubstr("has no {cam}, but there are 2 cameras")));
  o = Options(dir);
  o.background = (dir / "rec/cam1/%04d.png").string();
  EXPECT_THAT(InputErrorOf([&] { BuildCapture(o); }),
              AllOf(HasSubstr("--background"), HasSubstr("no {cam}")));
}

TEST(CaptureNewBadArg, CamerasBelowTheFloor) {
  // cam2 stands below z = 0.
  const camera::Rig rig({View("cam1", {3500, 3000, 2600}), View("cam2", {-3500, 2800, -1200}),
                         View("cam3", {-3300, -3000, 2000})});
  const fs::path dir = Recording("below", rig);
  EXPECT_THAT(InputErrorOf([&] { BuildCapture(Options(dir)); }),
              AllOf(HasSubstr("--calibration"), HasSubstr("both sides"), HasSubstr("cam2")));
}

TEST(CaptureNewBadArg, NoCommonView) {
  const camera::Rig rig({View("cam1", {0, 0, 2000}, {6000, 0, 1000}),
                         View("cam2", {0, 500, 2000}, {-6000, 500, 1000}),
                         View("cam3", {0, 1000, 2000}, {0, 9000, 1000})});
  const fs::path dir = Recording("no_view", rig);
  EXPECT_THAT(InputErrorOf([&] { BuildCapture(Options(dir)); }),
              HasSubstr("no common field of view"));
}

TEST(CaptureNewBadArg, FrameRates) {
  const fs::path dir = Recording("fps", GoodRig());
  // Image sequences have no rate of their own.
  CaptureNewOptions o = Options(dir);
  o.fps.reset();
  EXPECT_THAT(InputErrorOf([&] { BuildCapture(o); }),
              AllOf(HasSubstr("--fps"), HasSubstr("missing"), HasSubstr("cam1, cam2, cam3")));
  o.fps = -5;
  EXPECT_THAT(InputErrorOf([&] { BuildCapture(o); }),
              AllOf(HasSubstr("--fps"), HasSubstr("positive")));
  // Videos that disagree.
  for (const char* cam : {"cam1", "cam2", "cam3"})
    WriteVideo(dir / "rec" / cam / "v.avi", cam[3] == '2' ? 30 : 25, 4);
  o = Options(dir);
  o.video = (dir / "rec/{cam}/v.avi").string();
  o.fps.reset();
  EXPECT_THAT(InputErrorOf([&] { BuildCapture(o); }),
              AllOf(HasSubstr("--fps"), HasSubstr("disagree"), HasSubstr("cam2 30")));
  o.fps = 25;  // the user settles it
  const CaptureNewReport r = BuildCapture(o);
  EXPECT_EQ(r.capture.fps, 25);
  EXPECT_EQ(r.capture.frame_count, 4);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_THAT(r.warnings[0], HasSubstr("differs from cam2"));
}

TEST(CaptureNewBadArg, Offsets) {
  const fs::path dir = Recording("offsets", GoodRig());
  CaptureNewOptions o = Options(dir);
  o.offsets = {{"cam7", 2}};
  EXPECT_THAT(
      InputErrorOf([&] { BuildCapture(o); }),
      AllOf(HasSubstr("--offset"), HasSubstr("camera cam7"), HasSubstr("cam1, cam2, cam3")));
  o.offsets = {{"cam2", 5}};  // cam2 has only 3 frames
  EXPECT_THAT(InputErrorOf([&] { BuildCapture(o); }),
              AllOf(HasSubstr("--offset"), HasSubstr("share no frame")));
  for (const char* bad : {"cam2", "cam2=", "=3", "cam2=x", "cam2=3.5"})
    EXPECT_THAT(InputErrorOf([&] { ParseFrameOffsets({bad}); }),
                AllOf(HasSubstr("--offset"), HasSubstr("CAMERA=FRAMES")))
        << bad;
  EXPECT_THAT(InputErrorOf([&] { ParseFrameOffsets({"cam2=1", "cam2=2"}); }), HasSubstr("twice"));
}

TEST(CaptureNewBadArg, UnreadableBoardClip) {
  const fs::path dir = Recording("board", GoodRig());
  for (const char* cam : {"cam1", "cam2", "cam3"})
    std::ofstream(dir / "rec" / cam / "board.avi") << "not a video\n";
  CaptureNewOptions o = Options(dir);
  o.board_video = (dir / "rec/{cam}/board.avi").string();
  EXPECT_THAT(InputErrorOf([&] { BuildCapture(o); }),
              AllOf(HasSubstr("--board"), HasSubstr("missing")));
  o.board = camera::ParseBoardSpec("8x6:115");
  EXPECT_THAT(InputErrorOf([&] { BuildCapture(o); }),
              AllOf(HasSubstr("--board-video"), HasSubstr("board.avi"), HasSubstr("cannot open")));
  o.board_video = (dir / "rec/{cam}/none.avi").string();
  EXPECT_THAT(InputErrorOf([&] { BuildCapture(o); }),
              AllOf(HasSubstr("--board-video"), HasSubstr("file not found")));
  // A clip without a board in it: found by no camera, so no floor.
  o.board_video = (dir / "rec/{cam}/%04d.png").string();
  EXPECT_THAT(InputErrorOf([&] { BuildCapture(o); }),
              AllOf(HasSubstr("--board-video"), HasSubstr("found by 0 camera")));
  o.board_video.clear();
  EXPECT_THAT(InputErrorOf([&] { BuildCapture(o); }),
              AllOf(HasSubstr("--board-video"), HasSubstr("missing")));
}

TEST(CaptureNewBadArg, CalibrationsThatDoNotFit) {
  const fs::path dir = Recording("calib", GoodRig());
  CaptureNewOptions o = Options(dir);
  o.calibration = (dir / "calib/{cam}_missing.xml").string();
  EXPECT_THAT(
      InputErrorOf([&] { BuildCapture(o); }),
      AllOf(HasSubstr("--calibration"), HasSubstr("camera cam1"), HasSubstr("file not found")));
  // A calibration for other images.
  camera::WriteOpenCvCalibration(
      dir / "calib/cam2.xml",
      camera::Camera::LookAt("cam2", 640, 480, 520, {-3500, 2800, 2200}, {0, 0, 900}, {0, 0, 1}));
  o = Options(dir);
  EXPECT_THAT(InputErrorOf([&] { BuildCapture(o); }),
              AllOf(HasSubstr("640x480"), HasSubstr("160x120")));
  // One rig file without the capture's camera names.
  camera::WritePose2Sim(dir / "Calib.toml", camera::Rig({View("cam1", {3500, 3000, 2600}),
                                                         View("camX", {-3500, 2800, 2200})}));
  o.calibration = (dir / "Calib.toml").string();
  o.cameras = {"cam1", "cam2"};
  EXPECT_THAT(
      InputErrorOf([&] { BuildCapture(o); }),
      AllOf(HasSubstr("camera cam2"), HasSubstr("holds no camera"), HasSubstr("cam1, camX")));
}

TEST(CaptureNewBadArg, ImageSizesDiffer) {
  const fs::path dir = Recording("sizes", GoodRig());
  // cam3's first image has another size than its last.
  cv::imwrite((dir / "rec/cam3/0000.png").string(), cv::Mat(60, 80, CV_8U, cv::Scalar(0)));
  EXPECT_THAT(InputErrorOf([&] { BuildCapture(Options(dir)); }),
              AllOf(HasSubstr("0000.png"), HasSubstr("80x60"), HasSubstr("0002.png")));
  // cam3's images all have another size than the others'.
  for (int f = 0; f < 3; ++f)
    cv::imwrite((dir / "rec/cam3" / FormatFramePath("%04d.png", f)).string(),
                cv::Mat(60, 80, CV_8U, cv::Scalar(0)));
  EXPECT_THAT(InputErrorOf([&] { BuildCapture(Options(dir)); }),
              AllOf(HasSubstr("80x60"), HasSubstr("one image size")));
}

// A frame file cut short (a copy that stopped early): OpenCV would decode it partly, grey below
// the cut, and count it; it is refused naming the file.
TEST(CaptureNewBadArg, TruncatedImages) {
  const fs::path dir = Recording("truncated", GoodRig());
  const fs::path last = dir / "rec/cam2/0002.png";
  fs::resize_file(last, fs::file_size(last) / 2);
  EXPECT_THAT(InputErrorOf([&] { BuildCapture(Options(dir)); }),
              AllOf(HasSubstr("0002.png"), HasSubstr("truncated PNG")));
  // The same for a JPEG sequence.
  for (const camera::Camera& cam : GoodRig())
    for (int f = 0; f < 3; ++f)
      cv::imwrite((dir / "rec" / cam.name() / FormatFramePath("%04d.jpg", f)).string(),
                  cv::Mat(kH, kW, CV_8UC3, cv::Scalar::all(40 * f + 20)));
  const fs::path first = dir / "rec/cam3/0000.jpg";
  fs::resize_file(first, fs::file_size(first) - 40);
  CaptureNewOptions o = Options(dir);
  o.video = (dir / "rec/{cam}/%04d.jpg").string();
  EXPECT_THAT(InputErrorOf([&] { BuildCapture(o); }),
              AllOf(HasSubstr("0000.jpg"), HasSubstr("truncated JPEG")));
}

}  // namespace
}  // namespace umbra::io::capture_builder_badarg_test
