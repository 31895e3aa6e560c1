#include "umbra/image/image_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "umbra/util/atomic_file.h"
#include "umbra/util/error.h"

namespace umbra::image {
namespace {
namespace fs = std::filesystem;

class ImageFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("umbra_image_file_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  // A small colour image with distinct pixels.
  static cv::Mat Pattern() {
    cv::Mat m(7, 5, CV_8UC3);
    for (int y = 0; y < m.rows; ++y)
      for (int x = 0; x < m.cols; ++x)
        m.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(30 * x), static_cast<uchar>(20 * y),
                                          static_cast<uchar>(7 * x * y + 1));
    return m;
  }
  fs::path dir_;
};

TEST_F(ImageFileTest, PngRoundTripKeepsEveryPixel) {
  const fs::path path = dir_ / "frame.png";
  const cv::Mat image = Pattern();
  WriteImageAtomically(path, image, {cv::IMWRITE_PNG_COMPRESSION, 1});
  const cv::Mat back = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(back.size(), image.size());
  ASSERT_EQ(back.type(), image.type());
  EXPECT_EQ(cv::norm(back, image, cv::NORM_INF), 0.0);
  EXPECT_FALSE(fs::exists(path.string() + ".tmp"));
}

TEST_F(ImageFileTest, SameBytesAsImwrite) {
  const cv::Mat image = Pattern();
  ASSERT_TRUE(cv::imwrite((dir_ / "direct.png").string(), image));
  WriteImageAtomically(dir_ / "atomic.png", image);
  EXPECT_EQ(ReadWholeFile(dir_ / "atomic.png"), ReadWholeFile(dir_ / "direct.png"));
}

TEST_F(ImageFileTest, UnknownExtensionIsAnInputErrorAndWritesNothing) {
  const fs::path path = dir_ / "frame.notanimage";
  try {
    WriteImageAtomically(path, Pattern());
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), path.string());
  }
  EXPECT_THROW(WriteImageAtomically(dir_ / "no_extension", Pattern()), InputError);
  EXPECT_THROW(WriteImageAtomically(dir_ / "empty.png", cv::Mat()), InputError);
  EXPECT_TRUE(fs::is_empty(dir_));
}

}  // namespace
}  // namespace umbra::image
