#include "umbra/image/image_file.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <string_view>

#include "umbra/util/atomic_file.h"
#include "umbra/util/error.h"

namespace umbra::image {

void WriteImageAtomically(const std::filesystem::path& path, const cv::Mat& image,
                          const std::vector<int>& params) {
  const std::string extension = path.extension().string();
  if (extension.empty())
    throw InputError(path.string(), "",
                     "has no file extension to choose an image format by (expected e.g. .png)");
  if (image.empty()) throw InputError(path.string(), "", "cannot write an empty image");
  std::vector<uchar> bytes;
  bool encoded = false;
  std::string reason;
  try {
    encoded = cv::imencode(extension, image, bytes, params);
  } catch (const cv::Exception& e) {  // no codec for the extension, or an unsupported depth
    reason = ": " + e.err;
  }
  if (!encoded)
    throw InputError(path.string(), "",
                     "cannot encode the image as " + extension + " (" + std::to_string(image.cols) +
                         "x" + std::to_string(image.rows) + ", " +
                         std::to_string(image.channels()) + " channels)" + reason);
  WriteFileAtomically(path,
                      std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace umbra::image
