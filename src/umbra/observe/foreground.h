// The observed foreground of a capture, frame by frame: the binary images of a clean
// simulation, the silhouettes of a real recording segmented elsewhere, or the colour images
// segmented per camera by a background subtraction method (image/segmenter.h: codebook, median,
// mog2, knn) trained on the capture's empty-scene clips.
//
// Stateful methods (the codebook's layered update, MOG2/KNN learning) make a mask depend on the
// frames segmented before it. The source keeps their masks a function of the frame number
// alone: the mask of frame f is always the one after segmenting frames first_frame..f in order.
// Reading frames in increasing order costs nothing extra; skipping ahead (a resumed run, a
// later --start) first segments the frames in between, and going back trains the models again
// and replays from the capture's first frame.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "umbra/image/mask.h"
#include "umbra/image/segmenter.h"
#include "umbra/io/capture.h"

namespace umbra::observe {

class ForegroundSource {
 public:
  // Reads from the cameras `camera_index` (indices into capture.cameras) of a capture checked by
  // io::ValidateCapture. Trains a segmenter per camera (method `method`, see
  // image::MakeSegmenter; options.fps is set from the capture) on the background clips of a
  // colour capture. Throws InputError for an unknown realism, an unknown method (naming
  // `method_source`) and a colour capture without background clips.
  ForegroundSource(const io::Capture& capture, std::vector<int> camera_index,
                   const std::string& method = image::kDefaultSegmentation,
                   const image::SegmenterOptions& options = {},
                   const std::string& method_source = "--segmentation");

  // The foreground mask of every camera of frame number `frame`, in camera_index order.
  std::vector<image::Mask> Read(int frame);
  // Whether the masks come from background subtraction.
  bool segmented() const { return segment_; }
  // The segmentation method (also when the masks are read, not segmented).
  const std::string& method() const { return method_; }

 private:
  void Train();
  std::vector<image::Mask> SegmentFrame(int frame);

  const io::Capture* capture_;
  std::vector<int> camera_index_;
  std::string method_;
  image::SegmenterOptions options_;
  bool segment_ = false;
  bool stateful_ = false;
  int next_frame_ = 0;  // stateful: the frame the segmenters expect next
  std::vector<std::unique_ptr<image::Segmenter>> segmenters_;
  std::unique_ptr<io::FrameSource> source_;
};

// A stored binary image (any channel count or depth) as a mask: pixels above half of 8-bit
// white are foreground. `source` names the image in errors.
image::Mask BinaryImageToMask(const cv::Mat& image, const std::string& source);

}  // namespace umbra::observe
