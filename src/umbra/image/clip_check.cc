#include "umbra/image/clip_check.h"

#include "umbra/util/error.h"

namespace umbra::image::internal {

std::string DescribeFrame(const cv::Mat& m) {
  const char* depth[] = {"8U", "8S", "16U", "16S", "32S", "32F", "64F", "16F"};
  return std::to_string(m.cols) + "x" + std::to_string(m.rows) + " CV_" + depth[m.depth()] + "C" +
         std::to_string(m.channels());
}

void CheckEmptySceneClip(const std::vector<cv::Mat>& frames, const std::string& source) {
  if (frames.empty())
    throw InputError(source, "", "expected at least one empty-scene frame to train on, got none");
  const cv::Mat& first = frames[0];
  for (size_t i = 0; i < frames.size(); ++i) {
    const cv::Mat& f = frames[i];
    if (f.type() != CV_8UC3 || f.size() != first.size() || f.empty())
      throw InputError(source, "frame " + std::to_string(i),
                       "is " + DescribeFrame(f) + "; expected BGR " + std::to_string(first.cols) +
                           "x" + std::to_string(first.rows) + " CV_8UC3 like frame 0");
  }
}

}  // namespace umbra::image::internal
