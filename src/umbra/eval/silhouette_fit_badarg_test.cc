// Bad arguments of the silhouette fit: each refused with an InputError naming what is wrong.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "umbra/eval/silhouette_fit.h"
#include "umbra/testing/recording.h"
#include "umbra/testing/shared_data.h"
#include "umbra/util/error.h"

namespace umbra::eval::silhouette_fit_badarg_test {
namespace {

namespace fs = std::filesystem;

const fs::path& RecordingDir() {
  static const fs::path dir = testing::CleanWalkRecording("silhouette_fit_badarg_capture", 2, 1);
  return dir;
}

const io::Capture& Recording() {
  static const io::Capture capture = io::ReadCapture(RecordingDir());
  return capture;
}

template <typename F>
std::string MessageOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no InputError";
}

TEST(SilhouetteFitBadArg, RefusesMotionsThatShareNoFrameWithTheCapture) {
  const io::Motion truth = io::ReadMotion(Recording().Resolve(Recording().groundtruth.motion));
  io::Motion later = truth;
  later.first_frame = truth.first_frame + 100;
  const std::string m = MessageOf(
      [&] { CompareSilhouetteFit(Recording(), truth, later, {}, 1.0f, "T.json", "E.json"); });
  EXPECT_THAT(m, ::testing::HasSubstr("E.json"));
  EXPECT_THAT(m, ::testing::HasSubstr("shares no frame"));
}

TEST(SilhouetteFitBadArg, RefusesAnUnknownCamera) {
  const io::Motion truth = io::ReadMotion(Recording().Resolve(Recording().groundtruth.motion));
  const std::string m =
      MessageOf([&] { CompareSilhouetteFit(Recording(), truth, truth, {"nosuchcam"}); });
  EXPECT_THAT(m, ::testing::HasSubstr("nosuchcam"));
}

TEST(SilhouetteFitBadArg, RefusesAMissingEstimateMotion) {
  const fs::path missing = testing::ScratchDir("silhouette_fit_badarg_missing") / "motion.json";
  const std::string m = MessageOf([&] { FitAgainstCapture(RecordingDir(), missing); });
  EXPECT_THAT(m, ::testing::HasSubstr(missing.string()));
  EXPECT_THAT(m, ::testing::HasSubstr("missing"));
}

TEST(SilhouetteFitBadArg, RefusesACaptureWithoutTheTrueMotion) {
  // The same capture with its groundtruth.motion line taken out.
  const fs::path copy = testing::ScratchDir("silhouette_fit_badarg_no_truth");
  fs::copy(RecordingDir(), copy,
           fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  std::ifstream in(copy / "capture.toml");
  std::stringstream kept;
  int removed = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("motion = ", 0) == 0 && line.find("groundtruth") != std::string::npos) {
      ++removed;
      continue;
    }
    kept << line << "\n";
  }
  in.close();
  ASSERT_EQ(removed, 1);
  std::ofstream(copy / "capture.toml", std::ios::trunc) << kept.str();
  const fs::path estimate = Recording().Resolve(Recording().groundtruth.motion);
  const std::string m = MessageOf([&] { FitAgainstCapture(copy, estimate); });
  EXPECT_THAT(m, ::testing::HasSubstr("capture.toml"));
  EXPECT_THAT(m, ::testing::HasSubstr("groundtruth.motion"));
}

}  // namespace
}  // namespace umbra::eval::silhouette_fit_badarg_test
