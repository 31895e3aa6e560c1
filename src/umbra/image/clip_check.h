// Internal to image/: the checks every background model makes of its input frames.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace umbra::image::internal {

// "644x486 CV_8UC3": a frame's size and type, for error messages.
std::string DescribeFrame(const cv::Mat& m);

// Throws InputError(source, "frame i") unless the empty-scene clip is non-empty and every frame
// is BGR CV_8UC3 of frame 0's size.
void CheckEmptySceneClip(const std::vector<cv::Mat>& frames, const std::string& source);

}  // namespace umbra::image::internal
