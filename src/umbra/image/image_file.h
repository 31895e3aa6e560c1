// Images written through one place, atomically: encoded in memory with the codec that the path's
// extension names (.png, .jpg, .pgm, ...), then written with WriteFileAtomically (a temporary
// file beside the target, renamed over it), so a kill or a full disk never leaves half an image.
#pragma once

#include <filesystem>
#include <opencv2/core/mat.hpp>
#include <vector>

namespace umbra::image {

// Writes `image` to `path`, encoded by its extension with the cv::imwrite `params`
// (e.g. {cv::IMWRITE_PNG_COMPRESSION, 1}); the bytes are those cv::imwrite would write. Throws
// InputError(path) when the extension names no codec, the image cannot be encoded in it, or the
// file cannot be written; the target is then unchanged.
void WriteImageAtomically(const std::filesystem::path& path, const cv::Mat& image,
                          const std::vector<int>& params = {});

}  // namespace umbra::image
