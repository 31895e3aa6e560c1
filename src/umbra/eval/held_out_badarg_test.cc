// Bad input to the held-out camera check: each case names the option and what was expected.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "umbra/eval/held_out.h"
#include "umbra/io/run_files.h"
#include "umbra/testing/recording.h"
#include "umbra/testing/shared_data.h"

namespace umbra::eval::held_out_badarg_test {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;

const io::Capture& Recording() {
  static const io::Capture capture =
      io::ReadCapture(testing::CleanWalkRecording("held_out_badarg_capture", 4, 7));
  return capture;
}

io::Motion Truth() { return io::ReadMotion(Recording().Resolve(Recording().groundtruth.motion)); }

// The options of a check of `camera`.
HeldOutOptions Options(const std::string& camera, const std::string& segmentation = "",
                       const std::vector<std::string>& tracking_cameras = {}) {
  HeldOutOptions o;
  o.camera = camera;
  o.segmentation = segmentation;
  o.tracking_cameras = tracking_cameras;
  return o;
}

TEST(HeldOutBadArg, UnknownCameraNoSharedFramesAndSegmentation) {
  const io::Motion truth = Truth();
  EXPECT_THAT(testing::InputErrorOf([&] { HeldOutIoU(Recording(), truth, Options("cam4")); }),
              AllOf(HasSubstr("--camera"), HasSubstr("cam4"), HasSubstr("cam1")));
  io::Motion late = truth;
  late.first_frame = 10;
  EXPECT_THAT(testing::InputErrorOf([&] { HeldOutIoU(Recording(), late, Options("cam1")); }),
              HasSubstr("--motion: shares no frame with the capture: the motion holds frames "
                        "10..13, the capture 0..3"));
  EXPECT_THAT(
      testing::InputErrorOf([&] { HeldOutIoU(Recording(), truth, Options("cam1", "grabcut")); }),
      HasSubstr("--segmentation: unknown segmentation method 'grabcut'"));
}

TEST(HeldOutBadArg, ACameraUsedByTrackingIsAllowedButNoted) {
  const fs::path run = testing::ScratchDir("held_out_run");
  io::WriteRunSettings(run / "run.json", {{"cameras", {"cam1", "cam2"}}});
  const auto cameras = TrackingCameras(run / "motion.json");
  EXPECT_EQ(cameras, (std::vector<std::string>{"cam1", "cam2"}));
  EXPECT_TRUE(TrackingCameras(testing::ScratchDir("held_out_norun") / "motion.json").empty());
  const HeldOutResult used = HeldOutIoU(Recording(), Truth(), Options("cam2", "", cameras));
  EXPECT_TRUE(used.used_by_tracking);
  EXPECT_EQ(used.scored_frames, 4);
  const HeldOutResult held = HeldOutIoU(Recording(), Truth(), Options("cam3", "", cameras));
  EXPECT_FALSE(held.used_by_tracking);
}

}  // namespace
}  // namespace umbra::eval::held_out_badarg_test
