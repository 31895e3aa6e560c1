// Capture directories: write/read round trip, frame patterns, frame sources (images, videos).
#include "umbra/io/capture.h"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "umbra/body/pose.h"
#include "umbra/testing/shared_data.h"
#include "umbra/util/error.h"

namespace umbra::io {
namespace {

namespace fs = std::filesystem;

Capture SampleCapture() {
  Capture c;
  c.fps = 25;
  c.first_frame = 5;
  c.frame_count = 3;
  c.width = 64;
  c.height = 48;
  c.realism = "clean";
  c.seed = 7;
  c.generator = "capture_test \"quoted\"";
  c.rig_calibration = "calibration/Calib.toml";
  std::vector<camera::Camera> cams;
  for (int i = 0; i < 2; ++i) {
    const std::string name = "cam" + std::to_string(i + 1);
    cams.push_back(camera::Camera::LookAt(name, 64, 48, 60.0 + i,
                                          {3000.0 * (i ? -1 : 1), 500.0 * i, 1000.0}, {0, 0, 900},
                                          {0, 0, 1}));
    CaptureCamera cc;
    cc.name = name;
    cc.calibration = "calibration/" + name + ".xml";
    cc.images = "images/" + name + "/%06d.png";
    cc.silhouettes = "masks/" + name + "_%04d.png";
    cc.background = "background/" + name + "/%d.png";
    cc.background_frames = 2;
    if (i == 0) cc.blocking = {{{1.5, 2.0}, {30.25, 2.0}, {30.25, 20.0}}};
    c.cameras.push_back(cc);
  }
  c.rig = camera::Rig(cams);
  c.scene.light_direction = Eigen::Vector3d(0, 0.6, 0.8);
  c.scene.occluder = "table";
  c.scene.occluder_boxes.push_back({"table", {800, 0, 375}, {1200, 700, 750}, -90.0});
  c.scene.furniture.push_back({"shelf", {-2500, 1000, 550}, {1000, 350, 1100}, 90.0});
  c.scene.dynamic.type = "door";
  c.scene.dynamic.hinge = {0, 2000, 0};
  c.scene.dynamic.size = {900, 40, 2000};
  c.scene.dynamic.closed_yaw_deg = 10;
  c.scene.dynamic.swing_deg = 70;
  c.scene.dynamic.period_s = 4;
  c.scene.second_person = true;
  c.scene.second_person_motion = "groundtruth/second_person.json";
  CaptureSubject s;
  s.shape_file = "subject/shape.json";
  s.shape = body::Shape::MeanMale();
  s.shape->lengths[3] += 12.5;
  s.initial_set = "tracking";
  s.initial_values = body::ParameterSet::Tracking().NullPose({10, 20, 950});
  s.initial_values[3] = 45.0;  // file units: degrees
  c.subjects.push_back(s);
  CaptureSubject inline_subject;
  inline_subject.name = "guest";
  inline_subject.shape = body::Shape::MeanMale();
  inline_subject.initial_set = "upright";
  inline_subject.initial_values = body::ParameterSet::Upright().NullPose();
  c.subjects.push_back(inline_subject);
  c.groundtruth.joints = "groundtruth/joints.csv";
  c.groundtruth.notes = "line one\nline two";
  return c;
}

// Writes the capture and one image per frame (all streams).
fs::path WriteSample(const std::string& name, const Capture& c) {
  const fs::path dir = testing::ScratchDir(name) / "capture";
  WriteCapture(c, dir);
  for (const CaptureCamera& cam : c.cameras) {
    auto put = [&](const std::string& pattern, int frame) {
      const fs::path p = dir / FormatFramePath(pattern, frame);
      fs::create_directories(p.parent_path());
      cv::Mat img(c.height, c.width, CV_8U, cv::Scalar(frame));
      ASSERT_TRUE(cv::imwrite(p.string(), img));
    };
    for (int f = c.first_frame; f < c.first_frame + c.frame_count; ++f) {
      put(cam.images, f);
      put(cam.silhouettes, f);
    }
    for (int f = 0; f < cam.background_frames; ++f) put(cam.background, f);
  }
  return dir;
}

TEST(Capture, RoundTrip) {
  const Capture c = SampleCapture();
  const fs::path dir = WriteSample("capture_round_trip", c);
  const Capture r = ReadCapture(dir);
  ValidateCapture(r);
  EXPECT_EQ(r.root, dir);
  EXPECT_EQ(r.fps, c.fps);
  EXPECT_EQ(r.first_frame, 5);
  EXPECT_EQ(r.frame_count, 3);
  EXPECT_EQ(r.width, 64);
  EXPECT_EQ(r.height, 48);
  EXPECT_EQ(r.realism, "clean");
  EXPECT_EQ(r.seed, 7u);
  EXPECT_EQ(r.generator, c.generator);
  EXPECT_EQ(r.rig_calibration, c.rig_calibration);
  ASSERT_EQ(r.cameras.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(r.cameras[i].name, c.cameras[i].name);
    EXPECT_EQ(r.cameras[i].calibration, c.cameras[i].calibration);
    EXPECT_EQ(r.cameras[i].images, c.cameras[i].images);
    EXPECT_EQ(r.cameras[i].silhouettes, c.cameras[i].silhouettes);
    EXPECT_EQ(r.cameras[i].background, c.cameras[i].background);
    EXPECT_EQ(r.cameras[i].background_frames, 2);
  }
  EXPECT_TRUE(r.rig.IsApprox(c.rig, 1e-12));
  ASSERT_EQ(r.cameras[0].blocking.size(), 1u);
  EXPECT_EQ(r.cameras[0].blocking[0], c.cameras[0].blocking[0]);
  EXPECT_TRUE(r.cameras[1].blocking.empty());
  EXPECT_EQ(r.scene.light_direction, c.scene.light_direction);
  EXPECT_EQ(r.scene.occluder, "table");
  ASSERT_EQ(r.scene.occluder_boxes.size(), 1u);
  EXPECT_EQ(r.scene.occluder_boxes[0].centre, c.scene.occluder_boxes[0].centre);
  EXPECT_EQ(r.scene.occluder_boxes[0].size, c.scene.occluder_boxes[0].size);
  EXPECT_EQ(r.scene.occluder_boxes[0].yaw_deg, -90.0);
  ASSERT_EQ(r.scene.furniture.size(), 1u);
  EXPECT_EQ(r.scene.furniture[0].name, "shelf");
  EXPECT_EQ(r.scene.dynamic.type, "door");
  EXPECT_EQ(r.scene.dynamic.hinge, c.scene.dynamic.hinge);
  EXPECT_EQ(r.scene.dynamic.swing_deg, 70.0);
  EXPECT_TRUE(r.scene.second_person);
  EXPECT_EQ(r.scene.second_person_motion, c.scene.second_person_motion);
  ASSERT_EQ(r.subjects.size(), 2u);
  EXPECT_EQ(r.subjects[0].shape_file, "subject/shape.json");
  ASSERT_TRUE(r.subjects[0].shape);
  EXPECT_EQ(r.subjects[0].shape->lengths, c.subjects[0].shape->lengths);
  EXPECT_EQ(r.subjects[0].shape->slice_scales, c.subjects[0].shape->slice_scales);
  EXPECT_EQ(r.subjects[0].initial_set, "tracking");
  EXPECT_EQ(r.subjects[0].initial_values, c.subjects[0].initial_values);
  EXPECT_EQ(r.subjects[1].name, "guest");
  EXPECT_TRUE(r.subjects[1].shape_file.empty());
  ASSERT_TRUE(r.subjects[1].shape);  // inline
  EXPECT_EQ(r.subjects[1].shape->slice_scales, body::Shape::MeanMale().slice_scales);
  EXPECT_EQ(r.subjects[1].initial_set, "upright");
  EXPECT_EQ(r.groundtruth.joints, c.groundtruth.joints);
  EXPECT_EQ(r.groundtruth.notes, c.groundtruth.notes);

  // Writing what was read gives the same bytes.
  const fs::path again = testing::ScratchDir("capture_round_trip_again");
  WriteCapture(r, again);
  auto text = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(text(dir / "capture.toml"), text(again / "capture.toml"));
  // A capture.toml path works as well as its folder.
  EXPECT_EQ(ReadCapture(dir / "capture.toml").cameras.size(), 2u);
}

TEST(Capture, FramePatterns) {
  EXPECT_TRUE(IsFramePattern("images/%06d.png"));
  EXPECT_TRUE(IsFramePattern("a%%b/%d.jpg"));
  EXPECT_FALSE(IsFramePattern("video.mp4"));
  EXPECT_FALSE(IsFramePattern("%s.png"));
  EXPECT_FALSE(IsFramePattern("%d_%d.png"));
  EXPECT_FALSE(IsFramePattern("%06.2f.png"));
  EXPECT_EQ(FormatFramePath("images/cam1/%06d.png", 42), "images/cam1/000042.png");
  EXPECT_EQ(FormatFramePath("100%%/f%3i.png", 7), "100%/f  7.png");
  EXPECT_THROW(FormatFramePath("%s", 1), InputError);
}

TEST(Capture, FrameSourceReadsImagesAndVideos) {
  Capture c = SampleCapture();
  const fs::path dir = WriteSample("capture_sources", c);
  // Camera 2 as a video: 4 frames, each a different grey.
  {
    cv::VideoWriter video((dir / "cam2.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                          25, cv::Size(64, 48), true);
    ASSERT_TRUE(video.isOpened());
    for (int f = 0; f < 4; ++f) video.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(40 * f + 20)));
  }
  c.cameras[1].images = "cam2.avi";
  WriteCapture(c, dir);
  const Capture r = ReadCapture(dir);
  ValidateCapture(r);
  auto images = OpenFrameSource(r);
  EXPECT_EQ(images->num_cameras(), 2);
  for (int f : {5, 6, 7, 6, 5}) {  // out of order too
    const cv::Mat a = images->Read(f, 0);
    EXPECT_EQ(a.type(), CV_8U);
    EXPECT_EQ(a.at<std::uint8_t>(10, 10), f);
    const cv::Mat b = images->Read(f, 1);
    ASSERT_EQ(b.size(), cv::Size(64, 48));
    EXPECT_NEAR(b.at<cv::Vec3b>(24, 32)[0], 40 * (f - 5) + 20, 6);
  }
  auto background = OpenFrameSource(r, CaptureStream::kBackground);
  EXPECT_EQ(background->Read(1, 0).at<std::uint8_t>(0, 0), 1);
  EXPECT_THROW(background->Read(5, 0), InputError);
  EXPECT_THROW(OpenFrameSource(r, CaptureStream::kLabels), InputError);
}

TEST(Capture, CaptureNewKeysRoundTrip) {
  Capture c = SampleCapture();
  c.cameras[0].frame_offset = 2;
  c.cameras[0].original_calibration = "/data/rec/cam1/config.xml";
  c.calibration_note.present = true;
  c.calibration_note.rotation << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  c.calibration_note.translation = {10, -20, 30.5};
  c.calibration_note.scale = 1000;
  c.calibration_note.floor = "board";
  c.calibration_note.notes = "turned over";
  const fs::path dir = testing::ScratchDir("capture_new_keys");
  WriteCapture(c, dir);
  const Capture r = ReadCapture(dir);
  EXPECT_EQ(r.cameras[0].frame_offset, 2);
  EXPECT_EQ(r.cameras[1].frame_offset, 0);
  EXPECT_EQ(r.cameras[0].original_calibration, c.cameras[0].original_calibration);
  ASSERT_TRUE(r.calibration_note.present);
  EXPECT_EQ(r.calibration_note.rotation, c.calibration_note.rotation);
  EXPECT_EQ(r.calibration_note.translation, c.calibration_note.translation);
  EXPECT_EQ(r.calibration_note.scale, 1000);
  EXPECT_EQ(r.calibration_note.floor, "board");
  EXPECT_EQ(r.calibration_note.notes, "turned over");
  const fs::path again = testing::ScratchDir("capture_new_keys_again");
  WriteCapture(r, again);
  auto text = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(text(dir / "capture.toml"), text(again / "capture.toml"));
}

TEST(Capture, FrameOffsetsShiftTheImagesOnly) {
  // Camera 1's images are numbered two ahead; camera 2 is a video whose first frame is one
  // before the capture's first. Silhouettes keep the capture's numbering.
  Capture c = SampleCapture();
  const fs::path dir = WriteSample("capture_offsets", c);
  for (int f : {8, 9}) {
    const fs::path p = dir / FormatFramePath(c.cameras[0].images, f);
    ASSERT_TRUE(cv::imwrite(p.string(), cv::Mat(48, 64, CV_8U, cv::Scalar(f))));
  }
  {
    cv::VideoWriter video((dir / "cam2.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                          25, cv::Size(64, 48), true);
    ASSERT_TRUE(video.isOpened());
    for (int f = 0; f < 5; ++f) video.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(40 * f + 20)));
  }
  c.cameras[0].frame_offset = 2;
  c.cameras[1].images = "cam2.avi";
  c.cameras[1].frame_offset = 1;
  c.cameras[1].images_decoded_frames = 4;  // as if its last frame had not decoded
  WriteCapture(c, dir);
  const Capture r = ReadCapture(dir);
  ValidateCapture(r);
  auto images = OpenFrameSource(r);
  auto masks = OpenFrameSource(r, CaptureStream::kSilhouettes);
  for (int f : {5, 6, 7, 5}) {
    EXPECT_EQ(images->Read(f, 0).at<std::uint8_t>(10, 10), f + 2);
    EXPECT_EQ(masks->Read(f, 0).at<std::uint8_t>(10, 10), f);
    EXPECT_NEAR(images->Read(f, 1).at<cv::Vec3b>(24, 32)[0], 40 * (f - 5 + 1) + 20, 6);
  }
  // Frame 8 would be the video's frame 4, past the 4 frames that decode.
  try {
    images->Read(8, 1);
    ADD_FAILURE() << "read past the decoded frames";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("camera cam2, frame 8 (video frame 4)"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("decodes to 4 frames"), std::string::npos) << e.what();
  }
  // The capture's 3 frames need the video's frames 1..3: a count of 3 is too few.
  Capture short_count = r;
  short_count.cameras[1].images_decoded_frames = 3;
  EXPECT_THROW(ValidateCapture(short_count), InputError);
}

TEST(Capture, VideosAreCountedByWhatDecodesNotByTheirHeader) {
  // uu-seated's AVI headers say 428 frames; 426 decode.
  const fs::path video = testing::SharedData("real/uu-seated/cam1/video.avi");
  UMBRA_REQUIRE_FILE(video);
  EXPECT_EQ(CountVideoFrames(video), 426);
  EXPECT_EQ(static_cast<int>(cv::VideoCapture(video.string()).get(cv::CAP_PROP_FRAME_COUNT)), 428);
  Capture c;
  c.fps = 50;
  c.frame_count = 428;
  c.width = 644;
  c.height = 486;
  c.rig = camera::Rig(
      {camera::Camera::LookAt("cam1", 644, 486, 490, {0, -4000, 1500}, {0, 0, 900}, {0, 0, 1}),
       camera::Camera::LookAt("cam2", 644, 486, 490, {4000, 0, 1500}, {0, 0, 900}, {0, 0, 1})});
  for (const char* name : {"cam1", "cam2"}) {
    CaptureCamera cam;
    cam.name = name;
    cam.calibration = std::string("calibration/") + name + ".xml";
    cam.images = testing::SharedData(std::string("real/uu-seated/") + name + "/video.avi").string();
    c.cameras.push_back(cam);
  }
  const fs::path dir = testing::ScratchDir("capture_uu_count");
  WriteCapture(c, dir);
  ValidateOptions o;
  o.require_initial_pose = false;
  try {
    ValidateCapture(ReadCapture(dir), o);
    ADD_FAILURE() << "a capture of 428 frames from videos of 426 was accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("decodes to 426 frames (its header says 428)"), std::string::npos) << m;
    EXPECT_NE(m.find("frames.count to at most 426"), std::string::npos) << m;
  }
  c.frame_count = 426;
  WriteCapture(c, dir);
  const Capture ok = ReadCapture(dir);
  ValidateCapture(ok, o);
  auto images = OpenFrameSource(ok);
  EXPECT_EQ(images->Read(425, 0).size(), cv::Size(644, 486));
  EXPECT_THROW(images->Read(426, 0), InputError);
}

TEST(Capture, ShapeFiles) {
  const fs::path dir = testing::ScratchDir("capture_shape");
  body::Shape s = body::Shape::MeanMale();
  s.lengths[0] = 101.25;
  s.slice_scales[5] *= 1.1;
  WriteShapeFile(dir / "s.json", s);
  const body::Shape r = ReadShapeFile(dir / "s.json");
  EXPECT_EQ(r.lengths, s.lengths);
  EXPECT_EQ(r.slice_scales, s.slice_scales);
}

}  // namespace
}  // namespace umbra::io
