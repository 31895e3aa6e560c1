#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "umbra/initialize/initializer.h"
#include "umbra/initialize/visual_hull.h"
#include "umbra/testing/recording.h"
#include "umbra/testing/shared_data.h"
#include "umbra/util/error.h"

namespace umbra::initialize::initialize_badarg_test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::InputErrorOf;

const fs::path& Recording() {
  static const fs::path dir = testing::CleanWalkRecording("init_badarg_capture", 3, 4);
  return dir;
}

TEST(InitializeBadArg, OptionsOutsideTheCapture) {
  const io::Capture capture = io::ReadCapture(Recording());
  InitOptions o;
  o.shape_frames = 0;
  EXPECT_THAT(InputErrorOf([&] { Initialize(capture, o); }), HasSubstr("--frames"));
  o.shape_frames = 4;  // the capture has 3
  EXPECT_THAT(InputErrorOf([&] { Initialize(capture, o); }), HasSubstr("expected 1..3"));
  o = {};
  o.frame = 7;
  EXPECT_THAT(InputErrorOf([&] { Initialize(capture, o); }), HasSubstr("--start"));
  o = {};
  o.cameras = {"cam1", "nope"};
  EXPECT_THAT(InputErrorOf([&] { Initialize(capture, o); }), HasSubstr("nope"));
  o = {};
  o.sex = "other";
  EXPECT_THAT(InputErrorOf([&] { Initialize(capture, o); }), HasSubstr("--sex"));
}

// A copy of the recording whose first frame shows foreground only in the cameras `keep`.
io::Capture WithForegroundOnlyIn(const std::string& name, const std::vector<int>& keep) {
  const fs::path dir = testing::ScratchDir(name);
  fs::copy(Recording(), dir, fs::copy_options::recursive);
  const io::Capture capture = io::ReadCapture(dir);
  for (size_t c = 0; c < capture.cameras.size(); ++c) {
    if (std::find(keep.begin(), keep.end(), static_cast<int>(c)) != keep.end()) continue;
    const fs::path image =
        capture.Resolve(io::FormatFramePath(capture.cameras[c].images, capture.first_frame));
    cv::imwrite(image.string(), cv::Mat::zeros(capture.height, capture.width, CV_8U));
  }
  return capture;
}

TEST(InitializeBadArg, NoForegroundAtAll) {
  const io::Capture capture = WithForegroundOnlyIn("init_black", {});
  EXPECT_THAT(InputErrorOf([&] { Initialize(capture); }), HasSubstr("no foreground in any camera"));
}

TEST(InitializeBadArg, NoTwoCamerasSeeThePerson) {
  const io::Capture capture = WithForegroundOnlyIn("init_one_camera", {1});
  EXPECT_THAT(InputErrorOf([&] { Initialize(capture); }), HasSubstr("no two cameras"));
}

TEST(InitializeBadArg, HullMasksMustMatchTheRig) {
  const io::Capture capture = io::ReadCapture(Recording());
  std::vector<image::Mask> masks(2, image::Mask(capture.width, capture.height));
  EXPECT_THAT(InputErrorOf([&] { FindFootprint(capture.rig, masks); }), HasSubstr("2 foreground"));
  masks.assign(3, image::Mask(10, 10));
  EXPECT_THAT(InputErrorOf([&] { FindFootprint(capture.rig, masks); }), HasSubstr("10x10"));
}

}  // namespace
}  // namespace umbra::initialize::initialize_badarg_test
