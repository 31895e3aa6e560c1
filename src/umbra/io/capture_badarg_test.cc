// Captures that do not fit are refused before any work starts, with an InputError that names
// the file, the key (or camera and frame) and what was expected.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "umbra/body/pose.h"
#include "umbra/io/capture.h"
#include "umbra/testing/shared_data.h"
#include "umbra/util/error.h"

namespace umbra::io::capture_badarg_test {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;

std::string ErrorOf(const std::function<void()>& f) { return testing::InputErrorOf(f); }

// A valid two-camera capture of 3 frames (64x48) in a fresh folder.
fs::path ValidCapture(const std::string& name) {
  const fs::path dir = testing::ScratchDir("capture_badarg_" + name) / "cap";
  Capture c;
  c.first_frame = 0;
  c.frame_count = 3;
  c.width = 64;
  c.height = 48;
  c.realism = "clean";
  std::vector<camera::Camera> cams;
  for (int i = 0; i < 2; ++i) {
    const std::string n = "cam" + std::to_string(i + 1);
    cams.push_back(
        camera::Camera::LookAt(n, 64, 48, 60, {3000.0, 1000.0 * i, 1000}, {0, 0, 900}, {0, 0, 1}));
    CaptureCamera cc;
    cc.name = n;
    cc.calibration = "calibration/" + n + ".xml";
    cc.images = "images/" + n + "/%06d.png";
    c.cameras.push_back(cc);
  }
  c.rig = camera::Rig(cams);
  CaptureSubject s;
  s.shape_file = "shape.json";
  s.shape = body::Shape::MeanMale();
  s.initial_set = "tracking";
  s.initial_values = body::ParameterSet::Tracking().NullPose();
  c.subjects.push_back(s);
  WriteCapture(c, dir);
  for (const CaptureCamera& cam : c.cameras)
    for (int f = 0; f < 3; ++f) {
      const fs::path p = dir / FormatFramePath(cam.images, f);
      fs::create_directories(p.parent_path());
      cv::imwrite(p.string(), cv::Mat(48, 64, CV_8U, cv::Scalar(0)));
    }
  ValidateCapture(ReadCapture(dir));  // the starting point is fine
  return dir;
}

std::string Text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Replaces the first `from` in capture.toml by `to` (which must be there).
void Edit(const fs::path& dir, const std::string& from, const std::string& to) {
  std::string t = Text(dir / "capture.toml");
  const auto at = t.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  t.replace(at, from.size(), to);
  std::ofstream(dir / "capture.toml", std::ios::binary) << t;
}

std::string ReadError(const fs::path& dir) {
  return ErrorOf([&] { ReadCapture(dir); });
}
std::string ValidateError(const fs::path& dir, const ValidateOptions& o = {}) {
  return ErrorOf([&] { ValidateCapture(ReadCapture(dir), o); });
}

TEST(CaptureBadArg, NotACaptureFolder) {
  const fs::path dir = testing::ScratchDir("capture_badarg_empty");
  EXPECT_THAT(ReadError(dir), AllOf(HasSubstr("capture.toml"), HasSubstr("not a capture")));
  EXPECT_THAT(ReadError("/nonexistent/capture"), HasSubstr("no such capture"));
}

TEST(CaptureBadArg, NotToml) {
  const fs::path dir = ValidCapture("not_toml");
  Edit(dir, "fps = 25.0", "fps = = 25");
  EXPECT_THAT(ReadError(dir),
              AllOf(HasSubstr("capture.toml"), HasSubstr("line"), HasSubstr("not valid TOML")));
}

TEST(CaptureBadArg, UnknownKeys) {
  fs::path dir = ValidCapture("unknown_top");
  Edit(dir, "fps = 25.0", "fps = 25.0\nexposure = 3");
  EXPECT_THAT(ReadError(dir), AllOf(HasSubstr("capture.toml"), HasSubstr("key exposure"),
                                    HasSubstr("unknown key")));
  dir = ValidCapture("unknown_camera_key");
  Edit(dir, "name = \"cam2\"", "name = \"cam2\"\ngain = 2");
  EXPECT_THAT(ReadError(dir), AllOf(HasSubstr("key cameras[1].gain"), HasSubstr("unknown key")));
  dir = ValidCapture("unknown_pose_key");
  Edit(dir, "set = \"tracking\"", "set = \"tracking\"\nunits = \"deg\"");
  EXPECT_THAT(ReadError(dir), HasSubstr("key subjects[0].initial_pose.units"));
  dir = ValidCapture("unknown_scene_key");
  Edit(dir, "[scene]\n", "[scene]\nfog = true\n");
  EXPECT_THAT(ReadError(dir), HasSubstr("key scene.fog"));
}

TEST(CaptureBadArg, WrongTypes) {
  fs::path dir = ValidCapture("type_fps");
  Edit(dir, "fps = 25.0", "fps = \"fast\"");
  EXPECT_THAT(ReadError(dir),
              AllOf(HasSubstr("key fps"), HasSubstr("expected a number"), HasSubstr("string")));
  dir = ValidCapture("type_count");
  Edit(dir, "count = 3", "count = 3.5");
  EXPECT_THAT(ReadError(dir), AllOf(HasSubstr("key frames.count"), HasSubstr("integer")));
  dir = ValidCapture("type_cameras");
  Edit(dir, "[[cameras]]\nname = \"cam1\"", "[[cameras]]\nname = 1");
  EXPECT_THAT(ReadError(dir), AllOf(HasSubstr("key cameras[0].name"), HasSubstr("string")));
  dir = ValidCapture("type_second_person");
  Edit(dir, "enabled = false", "enabled = \"no\"");
  EXPECT_THAT(ReadError(dir),
              AllOf(HasSubstr("scene.second_person.enabled"), HasSubstr("true or false")));
  dir = ValidCapture("zero_frames");
  Edit(dir, "count = 3", "count = 0");
  EXPECT_THAT(ReadError(dir), AllOf(HasSubstr("key frames.count"), HasSubstr("at least one")));
}

TEST(CaptureBadArg, FormatAndVersion) {
  fs::path dir = ValidCapture("format");
  Edit(dir, "format = \"umbra-capture\"", "format = \"other\"");
  EXPECT_THAT(ReadError(dir), HasSubstr("key format"));
  dir = ValidCapture("version");
  Edit(dir, "version = 1", "version = 2");
  EXPECT_THAT(ReadError(dir), AllOf(HasSubstr("key version"), HasSubstr("unsupported")));
}

TEST(CaptureBadArg, MissingFrames) {
  const fs::path dir = ValidCapture("missing_frames");
  fs::remove(dir / "images/cam2/000001.png");
  EXPECT_THAT(ValidateError(dir), AllOf(HasSubstr("capture.toml"), HasSubstr("camera cam2"),
                                        HasSubstr("key images"), HasSubstr("1 of 3 frames missing"),
                                        HasSubstr("000001.png"), HasSubstr("frame 1")));
  // Asking for a longer range than recorded is the same mistake.
  const fs::path dir2 = ValidCapture("missing_frames_count");
  Edit(dir2, "count = 3", "count = 5");
  EXPECT_THAT(ValidateError(dir2), HasSubstr("2 of 5 frames missing"));
}

TEST(CaptureBadArg, ImageSizeDiffersFromCalibration) {
  const fs::path dir = ValidCapture("image_size");
  cv::imwrite((dir / "images/cam1/000002.png").string(), cv::Mat(24, 32, CV_8U));
  EXPECT_THAT(ValidateError(dir), AllOf(HasSubstr("000002.png"), HasSubstr("camera cam1"),
                                        HasSubstr("32x24"), HasSubstr("64x48")));
  // The calibration itself must match image_size.
  const fs::path dir2 = ValidCapture("calibration_size");
  Edit(dir2, "image_size = [64, 48]", "image_size = [640, 480]");
  EXPECT_THAT(ReadError(dir2), AllOf(HasSubstr("key cameras[0].calibration"), HasSubstr("64x48"),
                                     HasSubstr("640x480")));
}

TEST(CaptureBadArg, VideoWithTooFewFrames) {
  const fs::path dir = ValidCapture("video");
  {
    cv::VideoWriter video((dir / "cam1.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                          25, cv::Size(64, 48), true);
    ASSERT_TRUE(video.isOpened());
    for (int f = 0; f < 2; ++f) video.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(0)));
  }
  Edit(dir, "images = \"images/cam1/%06d.png\"", "images = \"cam1.avi\"");
  EXPECT_THAT(ValidateError(dir),
              AllOf(HasSubstr("cam1.avi"), HasSubstr("the video decodes to 2 frames"),
                    HasSubstr("0..2 (3 frames)"), HasSubstr("frames.count to at most 2")));
  // A cached count is trusted, and named.
  Edit(dir, "images = \"cam1.avi\"", "images = \"cam1.avi\"\nimages_decoded_frames = 1");
  EXPECT_THAT(ValidateError(dir), AllOf(HasSubstr("decodes to 1 frames"),
                                        HasSubstr("according to images_decoded_frames")));
  Edit(dir, "images_decoded_frames = 1", "frame_offset = -1");
  EXPECT_THAT(ValidateError(dir),
              AllOf(HasSubstr("frame_offset -1"), HasSubstr("frame_offset >= 0")));
  Edit(dir, "frame_offset = -1\n", "");
  Edit(dir, "images = \"cam1.avi\"", "images = \"missing.mp4\"");
  EXPECT_THAT(ValidateError(dir),
              AllOf(HasSubstr("video file not found"), HasSubstr("missing.mp4")));
}

TEST(CaptureBadArg, BadFramePattern) {
  const fs::path dir = ValidCapture("pattern");
  Edit(dir, "images/cam1/%06d.png", "images/cam1/%s.png");
  EXPECT_THAT(ReadError(dir),
              AllOf(HasSubstr("key cameras[0].images"), HasSubstr("not a frame pattern")));
}

TEST(CaptureBadArg, UnknownCameraInSubset) {
  const fs::path dir = ValidCapture("subset");
  ValidateOptions o;
  o.cameras = {"cam1", "cam9"};
  EXPECT_THAT(ValidateError(dir, o),
              AllOf(HasSubstr("--cameras"), HasSubstr("camera cam9"), HasSubstr("cam1, cam2")));
  o.cameras = {"cam2", "cam2"};
  EXPECT_THAT(ValidateError(dir, o), HasSubstr("named twice"));
  o.cameras = {"cam2"};
  fs::remove(dir / "images/cam1/000000.png");  // an unused camera is not checked
  EXPECT_NO_THROW(ValidateCapture(ReadCapture(dir), o));
}

TEST(CaptureBadArg, NoInitialPose) {
  fs::path dir = ValidCapture("no_pose");
  const std::string t = Text(dir / "capture.toml");
  const auto at = t.find("[subjects.initial_pose]");
  ASSERT_NE(at, std::string::npos);
  std::ofstream(dir / "capture.toml", std::ios::binary) << t.substr(0, at);
  EXPECT_THAT(ValidateError(dir),
              AllOf(HasSubstr("subjects[0].initial_pose"), HasSubstr("missing")));
  ValidateOptions o;
  o.require_initial_pose = false;
  EXPECT_NO_THROW(ValidateCapture(ReadCapture(dir), o));
  // No subject at all.
  const auto sub = t.find("[[subjects]]");
  std::ofstream(dir / "capture.toml", std::ios::binary) << t.substr(0, sub);
  EXPECT_THAT(ValidateError(dir), AllOf(HasSubstr("key subjects"), HasSubstr("initial pose")));
}

TEST(CaptureBadArg, BadInitialPose) {
  fs::path dir = ValidCapture("pose_values");
  Edit(dir, "values = [0.0, 0.0, 1000.0, ", "values = [0.0, 1000.0, ");
  EXPECT_THAT(ReadError(dir), AllOf(HasSubstr("subjects[0].initial_pose.values"),
                                    HasSubstr("expected 41 numbers")));
  dir = ValidCapture("pose_names");
  Edit(dir, "\"BEC.rt\", \"BEC.rn\"", "\"BEC.rn\", \"BEC.rt\"");
  EXPECT_THAT(ReadError(dir), AllOf(HasSubstr("initial_pose.parameters"), HasSubstr("BEC.rn"),
                                    HasSubstr("expected 'BEC.rt'")));
  dir = ValidCapture("pose_set");
  Edit(dir, "set = \"tracking\"", "set = \"lazy\"");
  EXPECT_THAT(ReadError(dir), AllOf(HasSubstr("initial_pose.set"), HasSubstr("lazy")));
}

TEST(CaptureBadArg, MissingFiles) {
  fs::path dir = ValidCapture("no_calibration");
  fs::remove(dir / "calibration/cam2.xml");
  EXPECT_THAT(ReadError(dir), AllOf(HasSubstr("key cameras[1].calibration"),
                                    HasSubstr("file not found"), HasSubstr("cam2.xml")));
  dir = ValidCapture("no_shape");
  fs::remove(dir / "shape.json");
  EXPECT_THAT(ReadError(dir), AllOf(HasSubstr("key subjects[0].shape"), HasSubstr("shape.json")));
}

TEST(CaptureBadArg, InconsistentCameras) {
  fs::path dir = ValidCapture("duplicate");
  Edit(dir, "name = \"cam2\"", "name = \"cam1\"");
  EXPECT_THAT(ReadError(dir), AllOf(HasSubstr("cameras[1].name"), HasSubstr("listed twice")));
  dir = ValidCapture("no_cameras");
  std::string t = Text(dir / "capture.toml");
  const auto a = t.find("[[cameras]]"), b = t.find("[scene]");
  t.erase(a, b - a);
  std::ofstream(dir / "capture.toml", std::ios::binary) << t;
  EXPECT_THAT(ReadError(dir), AllOf(HasSubstr("key cameras"), HasSubstr("missing")));
  dir = ValidCapture("background_frames");
  Edit(dir, "images = \"images/cam1/%06d.png\"",
       "images = \"images/cam1/%06d.png\"\nbackground_frames = 4");
  EXPECT_THAT(ReadError(dir),
              AllOf(HasSubstr("cameras[0].background_frames"), HasSubstr("without a background")));
}

TEST(CaptureBadArg, BadSceneLayers) {
  fs::path dir = ValidCapture("dynamic_type");
  Edit(dir, "[scene.dynamic]\ntype = \"none\"", "[scene.dynamic]\ntype = \"balloon\"");
  EXPECT_THAT(ReadError(dir), AllOf(HasSubstr("scene.dynamic.type"), HasSubstr("balloon")));
  dir = ValidCapture("dynamic_part");
  Edit(dir, "[scene.dynamic]\ntype = \"none\"",
       "[scene.dynamic]\ntype = \"box\"\nattached_to = \"TAIL\"\nsize = [1.0, 2.0, 3.0]");
  EXPECT_THAT(ReadError(dir), AllOf(HasSubstr("scene.dynamic.attached_to"), HasSubstr("TAIL")));
  dir = ValidCapture("occluder_box");
  Edit(dir, "[scene.occluder]\ntype = \"none\"",
       "[scene.occluder]\ntype = \"table\"\n[[scene.occluder.boxes]]\ncentre = [0, 0, 0]");
  EXPECT_THAT(ReadError(dir),
              AllOf(HasSubstr("scene.occluder.boxes[0].size"), HasSubstr("missing")));
}

}  // namespace
}  // namespace umbra::io::capture_badarg_test

namespace umbra::io::capture_badarg_test {
namespace {

TEST(CaptureBadArg, CaptureNewKeys) {
  const fs::path dir = ValidCapture("new_keys");
  Edit(dir, "images = \"images/cam1/%06d.png\"",
       "images = \"images/cam1/%06d.png\"\nimages_decoded_frames = 3");
  EXPECT_THAT(ReadError(dir), AllOf(HasSubstr("cameras[0].images_decoded_frames"),
                                    HasSubstr("without a video file")));
  Edit(dir, "images_decoded_frames = 3", "images_decoded_frames = 0");
  EXPECT_THAT(ReadError(dir), HasSubstr("(>= 1)"));
  Edit(dir, "images_decoded_frames = 0", "frame_offset = 1.5");
  EXPECT_THAT(ReadError(dir), AllOf(HasSubstr("frame_offset"), HasSubstr("integer")));
  Edit(dir, "frame_offset = 1.5", "frame_offset = -1");
  EXPECT_THAT(ValidateError(dir), AllOf(HasSubstr("frame_offset -1"), HasSubstr("negative")));
  Edit(dir, "frame_offset = -1", "frame_offset = 1");  // images 1..3: 3 is missing
  EXPECT_THAT(ValidateError(dir), AllOf(HasSubstr("1 of 3 frames missing"), HasSubstr("000003")));
  Edit(dir, "frame_offset = 1\n", "");
  const std::string calibration =
      "[calibration]\nrotation = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\ntranslation = [0, 0, 0]\n"
      "scale = 1.0\n\n[[cameras]]";
  Edit(dir, "[[cameras]]", calibration);
  ValidateOptions no_pose;
  no_pose.require_initial_pose = false;
  ValidateCapture(ReadCapture(dir), no_pose);
  Edit(dir, "rotation = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]",
       "rotation = [[1, 0, 0], [0, 1, 0], [0, 0, -1]]");
  EXPECT_THAT(ReadError(dir), AllOf(HasSubstr("calibration.rotation"), HasSubstr("determinant")));
  Edit(dir, "[0, 0, -1]]", "[0, 0, 1], [0, 0, 1]]");
  EXPECT_THAT(ReadError(dir), HasSubstr("3x3"));
  Edit(dir, "[0, 0, 1], [0, 0, 1]]", "[0, 0, 1]]\nwhat = 1");
  EXPECT_THAT(ReadError(dir), AllOf(HasSubstr("calibration.what"), HasSubstr("unknown key")));
  Edit(dir, "\nwhat = 1", "");
  Edit(dir, "scale = 1.0", "scale = 0.0");
  EXPECT_THAT(ReadError(dir), AllOf(HasSubstr("calibration.scale"), HasSubstr("positive")));
}

}  // namespace
}  // namespace umbra::io::capture_badarg_test
