// Bad input to `umbra segment` (SegmentCapture): an output folder inside the capture, a capture
// without colour images or background clips, an unknown method or camera, no frames.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "umbra/observe/segment_capture.h"
#include "umbra/testing/recording.h"
#include "umbra/testing/shared_data.h"

namespace umbra::observe {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using umbra::testing::InputErrorOf;

const io::Capture& Realistic() {
  static const io::Capture capture =
      io::ReadCapture(testing::RealisticWalkRecording("segment_badarg_capture", 2, 4, 5));
  return capture;
}

TEST(SegmentCaptureBadArg, RefusesAnOutputFolderInsideTheCapture) {
  const io::Capture& capture = Realistic();
  for (const fs::path& out : {capture.root / "masks", capture.root, capture.root / "a" / "..",
                              capture.root / "groundtruth" / "x"}) {
    SCOPED_TRACE(out);
    const std::string msg = InputErrorOf([&] { SegmentCapture(capture, out, {}); });
    EXPECT_THAT(msg, HasSubstr("--out"));
    EXPECT_THAT(msg, HasSubstr("is inside the capture folder"));
  }
  EXPECT_FALSE(fs::exists(capture.root / "masks"));
  EXPECT_FALSE(fs::exists(capture.root / "contact_sheet.png"));
  EXPECT_FALSE(fs::exists(capture.root / "groundtruth" / "x"));
}

TEST(SegmentCaptureBadArg, RefusesACleanCapture) {
  const io::Capture clean = io::ReadCapture(testing::CleanWalkRecording("segment_clean", 2, 4));
  EXPECT_THAT(
      InputErrorOf([&] { SegmentCapture(clean, testing::ScratchDir("segment_clean_out"), {}); }),
      HasSubstr("segmentation needs colour images"));
}

TEST(SegmentCaptureBadArg, UnknownMethodCameraOrNoFrames) {
  const fs::path out = testing::ScratchDir("segment_badarg_out");
  SegmentCaptureOptions o;
  o.method = "grabcut";
  EXPECT_THAT(InputErrorOf([&] { SegmentCapture(Realistic(), out, o); }),
              HasSubstr("--method: unknown segmentation method 'grabcut'"));
  o = {};
  o.cameras = {"nocam"};
  EXPECT_THAT(InputErrorOf([&] { SegmentCapture(Realistic(), out, o); }), HasSubstr("nocam"));
  o = {};
  o.frames = 0;
  EXPECT_THAT(InputErrorOf([&] { SegmentCapture(Realistic(), out, o); }), HasSubstr("--frames"));
  EXPECT_TRUE(fs::is_empty(out));
}

}  // namespace
}  // namespace umbra::observe
