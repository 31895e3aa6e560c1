// umbra capture new's library: camera discovery, frame ranges after offsets, calibrations in
// foreign worlds turned into umbra's, and the uu-seated recording end to end.
#include "umbra/io/capture_builder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "umbra/camera/calibration_io.h"
#include "umbra/testing/shared_data.h"
#include "umbra/util/error.h"

namespace umbra::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr int kW = 160, kH = 120;

// Four cameras 2-2.6 m up in the corners of a room, in umbra's world.
camera::Rig StudioRig() {
  const Eigen::Vector3d middle(0, 0, 900);
  auto view = [&](const std::string& name, const Eigen::Vector3d& eye) {
    return camera::Camera::LookAt(name, kW, kH, 130, eye, middle, Eigen::Vector3d::UnitZ());
  };
  return camera::Rig({view("cam1", {3500, 3000, 2600}), view("cam2", {-3500, 2800, 2200}),
                      view("cam3", {-3300, -3000, 2000}), view("cam10", {3400, -2900, 2400})});
}

// A recording in `dir`: per camera rec/<cam>/%04d.png frames first..first+count-1 (each
// image's grey is its number) and calib/<cam>.xml in the world `to` (umbra -> calibration).
struct Recording {
  fs::path dir;
  camera::Rig truth;
};
Recording WriteRecording(const std::string& name,
                         const std::map<std::string, std::pair<int, int>>& frames,
                         const camera::WorldTransform& to) {
  Recording r{testing::ScratchDir(name), StudioRig()};
  const camera::Rig calib = camera::TransformRig(r.truth, to);
  for (const camera::Camera& cam : calib) {
    fs::create_directories(r.dir / "calib");
    camera::WriteOpenCvCalibration(r.dir / "calib" / (cam.name() + ".xml"), cam);
    const auto [first, count] = frames.at(cam.name());
    fs::create_directories(r.dir / "rec" / cam.name());
    for (int f = first; f < first + count; ++f)
      cv::imwrite((r.dir / "rec" / cam.name() / FormatFramePath("%04d.png", f)).string(),
                  cv::Mat(kH, kW, CV_8U, cv::Scalar(f)));
  }
  return r;
}

CaptureNewOptions Options(const Recording& r) {
  CaptureNewOptions o;
  o.video = (r.dir / "rec/{cam}/%04d.png").string();
  o.calibration = (r.dir / "calib/{cam}.xml").string();
  o.fps = 25;
  return o;
}

TEST(CaptureNew, PatternsAndOffsets) {
  EXPECT_TRUE(HasCamPlaceholder("rec/{cam}/video.avi"));
  EXPECT_FALSE(HasCamPlaceholder("rec/cam1/video.avi"));
  EXPECT_EQ(SubstituteCam("{cam}/{cam}.avi", "c2"), "c2/c2.avi");
  const auto offsets = ParseFrameOffsets({"cam2=3", "cam10=-2"});
  EXPECT_EQ(offsets.at("cam2"), 3);
  EXPECT_EQ(offsets.at("cam10"), -2);
}

TEST(CaptureNew, DiscoversCamerasInNaturalOrder) {
  const Recording r =
      WriteRecording("capture_new_discover",
                     {{"cam1", {0, 3}}, {"cam2", {0, 3}}, {"cam3", {0, 3}}, {"cam10", {0, 3}}}, {});
  fs::create_directories(r.dir / "rec" / "notes");  // no frames: not a camera
  EXPECT_EQ(DiscoverCameras((r.dir / "rec/{cam}/%04d.png").string(), "--video"),
            (std::vector<std::string>{"cam1", "cam2", "cam3", "cam10"}));
  // {cam} inside a file name, and in a folder and a file name at once.
  for (const char* cam : {"a", "b"}) {
    std::ofstream(r.dir / (std::string("take_") + cam + ".avi")) << "x";
    fs::create_directories(r.dir / cam);
    std::ofstream(r.dir / cam / (std::string(cam) + ".xml")) << "x";
  }
  EXPECT_EQ(DiscoverCameras((r.dir / "take_{cam}.avi").string(), "--video"),
            (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(DiscoverCameras((r.dir / "{cam}/{cam}.xml").string(), "--calibration"),
            (std::vector<std::string>{"a", "b"}));
}

TEST(CaptureNew, ImageSequencesWithOffsetsShareTheirCommonFrames) {
  // cam2 starts recording later (its frames 3.. are the others' 0..) and cam3's files are
  // numbered from 1; cam10 stops early.
  const Recording r = WriteRecording(
      "capture_new_offsets",
      {{"cam1", {0, 10}}, {"cam2", {0, 12}}, {"cam3", {1, 10}}, {"cam10", {0, 8}}}, {});
  CaptureNewOptions o = Options(r);
  o.offsets = {{"cam2", 3}};
  const CaptureNewReport report = BuildCapture(o);
  const Capture& c = report.capture;
  // Common clock: cam1 0..9, cam2 -3..8, cam3 1..10, cam10 0..7: the moments 1..7.
  EXPECT_EQ(c.first_frame, 0);
  EXPECT_EQ(c.frame_count, 7);
  EXPECT_EQ(c.cameras[0].frame_offset, 1);
  EXPECT_EQ(c.cameras[1].frame_offset, 4);
  EXPECT_EQ(c.cameras[2].frame_offset, 1);
  EXPECT_EQ(c.cameras[3].frame_offset, 1);
  EXPECT_EQ(report.sources[2].first, 1);
  EXPECT_EQ(report.sources[2].frames, 10);
  const fs::path out = testing::ScratchDir("capture_new_offsets_out");
  const Capture back = WriteNewCapture(report, out);
  auto images = OpenFrameSource(back);
  for (int f = 0; f < back.frame_count; ++f) {
    EXPECT_EQ(images->Read(f, 0).at<std::uint8_t>(0, 0), f + 1);  // cam1's own frame
    EXPECT_EQ(images->Read(f, 1).at<std::uint8_t>(0, 0), f + 4);  // cam2's, 3 later
  }
  EXPECT_EQ(back.fps, 25);
  EXPECT_TRUE(back.rig.IsApprox(report.alignment.rig, 1e-12));
}

TEST(CaptureNew, TurnsAForeignWorldIntoUmbras) {
  // The calibrations are in metres with z down and the origin elsewhere.
  camera::WorldTransform to;
  to.rotation = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix() *
                Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  to.translation = Eigen::Vector3d(1.5, -0.4, 0.0);
  to.scale = 0.001;
  const Recording r =
      WriteRecording("capture_new_world",
                     {{"cam1", {0, 4}}, {"cam2", {0, 4}}, {"cam3", {0, 4}}, {"cam10", {0, 4}}}, to);
  const CaptureNewReport report = BuildCapture(Options(r));
  const Capture& c = report.capture;
  ASSERT_EQ(c.rig.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    // Same heights, same view elevation, same distances: the studio as it was.
    EXPECT_NEAR(c.rig[i].Centre().z(), r.truth[i].Centre().z(), 1e-6) << c.cameras[i].name;
    EXPECT_NEAR(c.rig[i].ViewDirection().z(), r.truth[i].ViewDirection().z(), 1e-9);
    for (std::size_t j = 0; j < 4; ++j)
      EXPECT_NEAR((c.rig[i].Centre() - c.rig[j].Centre()).norm(),
                  (r.truth[i].Centre() - r.truth[j].Centre()).norm(), 1e-6);
  }
  EXPECT_EQ(c.calibration_note.scale, 1000.0);
  EXPECT_THAT(c.calibration_note.notes, HasSubstr("z pointed down"));
  EXPECT_THAT(c.calibration_note.notes, HasSubstr("metres"));
  EXPECT_FALSE(report.scale_verified);
  ASSERT_FALSE(report.warnings.empty());
  EXPECT_THAT(report.warnings.back(), HasSubstr("not verified"));
  // Written, read back and validated; no initial pose needed yet.
  const Capture back = WriteNewCapture(report, testing::ScratchDir("capture_new_world_out"));
  EXPECT_TRUE(back.subjects.empty());
  EXPECT_EQ(back.cameras[0].original_calibration, (r.dir / "calib/cam1.xml").string());
  // Tracking still refuses it until umbra init adds the pose.
  EXPECT_THROW(ValidateCapture(back), InputError);
}

// uu-seated end to end.
fs::path Uu(const std::string& rel) { return testing::SharedData("real/uu-seated/" + rel); }

CaptureNewOptions UuOptions(const std::string& calibration, bool board) {
  CaptureNewOptions o;
  o.video = Uu("{cam}/video.avi").string();
  o.calibration = Uu("{cam}/" + calibration).string();
  o.background = Uu("{cam}/background.avi").string();
  if (board) {
    o.board_video = Uu("{cam}/checkerboard.avi").string();
    o.board = camera::ParseBoardSpec("8x6:115");
  }
  return o;
}

TEST(CaptureNew, UuSeatedFromVideosToAValidCapture) {
  UMBRA_REQUIRE_FILE(Uu("cam4/checkerboard.avi"));
  const CaptureNewReport report = BuildCapture(UuOptions("config.xml", true));
  const Capture& c = report.capture;
  ASSERT_EQ(c.cameras.size(), 4u);
  EXPECT_EQ(c.width, 644);
  EXPECT_EQ(c.height, 486);
  EXPECT_EQ(c.fps, 50);
  // The headers say 428 frames; 426 decode.
  EXPECT_EQ(c.frame_count, 426);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(report.sources[i].header_frames, 428);
    EXPECT_EQ(report.sources[i].frames, 426);
    EXPECT_EQ(c.cameras[i].images_decoded_frames, 426);
    EXPECT_GE(c.cameras[i].background_frames, 130);
    // Up from the cameras: every camera above the floor, at a studio's height.
    EXPECT_GT(c.rig[i].Centre().z(), 1000) << c.cameras[i].name;
    EXPECT_LT(c.rig[i].Centre().z(), 2500);
  }
  ASSERT_TRUE(report.board);
  EXPECT_TRUE(report.scale_verified);
  EXPECT_LT(std::abs(report.board_scale_error), 0.05);
  EXPECT_EQ(report.alignment.geometry.column_cameras, 4);
  const fs::path out = testing::ScratchDir("capture_new_uu");
  const Capture back = WriteNewCapture(report, out);
  ValidateOptions o;
  o.require_initial_pose = false;
  ValidateCapture(back, o);  // without decoding again: the counts are in capture.toml
  EXPECT_EQ(back.cameras[0].images_decoded_frames, 426);
  // The board, triangulated through the written calibrations, lies on the floor.
  std::vector<std::vector<Eigen::Vector2d>> corners;
  for (const auto& cam : back.cameras)
    corners.push_back(FindStillBoard(Uu(cam.name + "/checkerboard.avi").string(),
                                     camera::ParseBoardSpec("8x6:115"), "test")
                          .corners);
  const camera::TriangulatedBoard t =
      camera::TriangulateBoard(back.rig, corners, camera::ParseBoardSpec("8x6:115"), "test");
  EXPECT_GT(t.normal.z(), 0.9999);
  for (const auto& p : t.points) EXPECT_NEAR(p.z(), 0.0, 15.0);  // plane fit ~3 mm RMS
}

TEST(CaptureNew, UuSeatedAlternativeCalibrationIsCaught) {
  UMBRA_REQUIRE_FILE(Uu("cam4/config_alt.xml"));
  // With the board: its squares measure ~30 % too large, so the scale is refused.
  const std::string error =
      testing::InputErrorOf([&] { BuildCapture(UuOptions("config_alt.xml", true)); });
  EXPECT_THAT(error, HasSubstr("metric scale is wrong"));
  EXPECT_THAT(error, HasSubstr("--fix-scale"));
  // Without a board: turned over (its z points down), but the scale cannot be verified.
  const CaptureNewReport report = BuildCapture(UuOptions("config_alt.xml", false));
  EXPECT_THAT(report.capture.calibration_note.notes, HasSubstr("z pointed down"));
  for (const auto& cam : report.capture.rig) EXPECT_GT(cam.Centre().z(), 1000);
  EXPECT_FALSE(report.scale_verified);
  EXPECT_THAT(report.warnings.back(), HasSubstr("not verified"));
}

}  // namespace
}  // namespace umbra::io
