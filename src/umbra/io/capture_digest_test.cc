// The capture digest of run.json: it changes with what a run reads, and only with that.
#include "umbra/io/capture_digest.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "umbra/testing/shared_data.h"
#include "umbra/util/atomic_file.h"

namespace umbra::io {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 6;

// Two cameras, frames 0..5 as PNG files (images and silhouettes), a 2-frame background clip.
Capture Sample() {
  Capture c;
  c.fps = 25;
  c.first_frame = 0;
  c.frame_count = kFrames;
  c.width = 32;
  c.height = 24;
  c.realism = "clean";
  std::vector<camera::Camera> cams;
  for (int i = 0; i < 2; ++i) {
    const std::string name = "cam" + std::to_string(i + 1);
    cams.push_back(camera::Camera::LookAt(name, 32, 24, 60.0, {3000.0 * (i ? -1 : 1), 0, 1000.0},
                                          {0, 0, 900}, {0, 0, 1}));
    CaptureCamera cc;
    cc.name = name;
    cc.calibration = "calibration/" + name + ".xml";
    cc.images = "images/" + name + "/%06d.png";
    cc.silhouettes = "silhouettes/" + name + "/%06d.png";
    cc.background = "background/" + name + "/%06d.png";
    cc.background_frames = 2;
    c.cameras.push_back(cc);
  }
  c.rig = camera::Rig(cams);
  return c;
}

void WriteImage(const fs::path& path, int value) {
  fs::create_directories(path.parent_path());
  ASSERT_TRUE(cv::imwrite(path.string(), cv::Mat(24, 32, CV_8U, cv::Scalar(value))));
}

fs::path WriteSample(const std::string& name) {
  const fs::path dir = testing::ScratchDir(name) / "capture";
  Capture c = Sample();
  WriteCapture(c, dir);
  for (const CaptureCamera& cam : c.cameras) {
    for (int f = 0; f < kFrames; ++f) {
      WriteImage(dir / FormatFramePath(cam.images, f), 10 + f);
      WriteImage(dir / FormatFramePath(cam.silhouettes, f), f % 2 ? 255 : 0);
    }
    for (int f = 0; f < cam.background_frames; ++f)
      WriteImage(dir / FormatFramePath(cam.background, f), 100 + f);
  }
  return dir;
}

// One byte of `path` changed, its size kept (a stat alone cannot see it).
void FlipByte(const fs::path& path) {
  std::string bytes = ReadWholeFile(path);
  ASSERT_FALSE(bytes.empty());
  bytes[bytes.size() / 2] ^= 0x5a;
  WriteFileAtomically(path, bytes);
}

std::string Digest(const fs::path& dir, int start = 0, int count = kFrames) {
  return CaptureDigest(ReadCapture(dir), start, count);
}

TEST(CaptureDigestTest, SameForAnIdenticalCopyAtAnotherPath) {
  const fs::path dir = WriteSample("digest_copy");
  const std::string digest = Digest(dir);
  EXPECT_EQ(digest.size(), 16u);
  EXPECT_EQ(digest.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_EQ(Digest(dir), digest);  // deterministic
  const fs::path copy = dir.parent_path() / "elsewhere" / "capture";
  fs::create_directories(copy.parent_path());
  fs::copy(dir, copy, fs::copy_options::recursive);
  EXPECT_EQ(Digest(copy), digest);
}

TEST(CaptureDigestTest, ChangesWithTheFirstOrLastFrameOfTheRange) {
  const fs::path dir = WriteSample("digest_frames");
  const Capture c = Sample();
  const std::string before = Digest(dir, 1, 4);  // frames 1..4
  FlipByte(dir / FormatFramePath(c.cameras[1].images, 1));
  const std::string after_first = Digest(dir, 1, 4);
  EXPECT_NE(after_first, before);
  FlipByte(dir / FormatFramePath(c.cameras[0].images, 4));
  EXPECT_NE(Digest(dir, 1, 4), after_first);
}

TEST(CaptureDigestTest, ChangesWithTheSizeOfAMiddleFrameOrASilhouette) {
  const fs::path dir = WriteSample("digest_sizes");
  const Capture c = Sample();
  std::string digest = Digest(dir);
  WriteFileAtomically(dir / FormatFramePath(c.cameras[0].images, 2),
                      ReadWholeFile(dir / FormatFramePath(c.cameras[0].images, 2)) + "x");
  EXPECT_NE(Digest(dir), digest);
  digest = Digest(dir);
  FlipByte(dir / FormatFramePath(c.cameras[1].silhouettes, kFrames - 1));
  EXPECT_NE(Digest(dir), digest);
  digest = Digest(dir);
  FlipByte(dir / FormatFramePath(c.cameras[0].background, 1));
  EXPECT_NE(Digest(dir), digest);
}

TEST(CaptureDigestTest, FramesOutsideTheRangeDoNotCount) {
  const fs::path dir = WriteSample("digest_range");
  const Capture c = Sample();
  const std::string digest = Digest(dir, 0, 3);
  FlipByte(dir / FormatFramePath(c.cameras[0].images, 4));
  fs::remove(dir / FormatFramePath(c.cameras[1].images, 5));
  EXPECT_EQ(Digest(dir, 0, 3), digest);
  EXPECT_NE(Digest(dir, 0, 4), digest);  // another range is another run
}

TEST(CaptureDigestTest, ChangesWithCaptureTomlOrACalibration) {
  const fs::path dir = WriteSample("digest_files");
  std::string digest = Digest(dir);
  WriteFileAtomically(dir / "capture.toml", ReadWholeFile(dir / "capture.toml") + "# edited\n");
  EXPECT_NE(Digest(dir), digest);
  digest = Digest(dir);
  // The same camera, 1 mm further away: a calibration changed, capture.toml did not.
  Capture moved = Sample();
  camera::Rig rig;
  for (size_t i = 0; i < moved.rig.size(); ++i)
    rig.Add(i == 1 ? camera::Camera::LookAt("cam2", 32, 24, 60.0, {-3001.0, 0, 1000.0}, {0, 0, 900},
                                            {0, 0, 1})
                   : moved.rig[i]);
  const std::string toml = ReadWholeFile(dir / "capture.toml");
  moved.rig = rig;
  WriteCapture(moved, dir);
  WriteFileAtomically(dir / "capture.toml", toml);  // keep the edited capture.toml
  EXPECT_NE(Digest(dir), digest);
}

TEST(CaptureDigestTest, VideoEntersBySizeAndItsFirstAndLastMebibyte) {
  // The digest never decodes a video: any file named as one shows how it is read.
  const fs::path dir = WriteSample("digest_video");
  Capture c = ReadCapture(dir);
  c.cameras[0].images = "cam1.avi";
  std::string bytes(3 << 20, '\0');
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>((i * 7919) >> 5);
  WriteFileAtomically(dir / "cam1.avi", bytes);
  const std::string digest = CaptureDigest(c, 0, kFrames);
  bytes[(3 << 20) - 10] ^= 1;  // in the last MiB
  WriteFileAtomically(dir / "cam1.avi", bytes);
  const std::string tail_changed = CaptureDigest(c, 0, kFrames);
  EXPECT_NE(tail_changed, digest);
  bytes[100] ^= 1;  // in the first MiB
  WriteFileAtomically(dir / "cam1.avi", bytes);
  const std::string head_changed = CaptureDigest(c, 0, kFrames);
  EXPECT_NE(head_changed, tail_changed);
  bytes.push_back('x');  // the size
  WriteFileAtomically(dir / "cam1.avi", bytes);
  EXPECT_NE(CaptureDigest(c, 0, kFrames), head_changed);
}

}  // namespace
}  // namespace umbra::io
