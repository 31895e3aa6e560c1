// Connected components of run-length masks, for cleaning segmentation output (thesis 4.3):
// union-find over runs, O(runs) (near-linear), never touching individual pixels.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "umbra/image/mask.h"

namespace umbra::image {

enum class Connectivity { k4, k8 };

struct Component {
  int64_t area = 0;
  cv::Rect box;
};

// The connected components of `a`, ordered by their first run (top to bottom, left to right).
std::vector<Component> Components(const Mask& a, Connectivity connectivity = Connectivity::k8);

// `a` without the components of fewer than `min_area` pixels. min_area <= 1 keeps everything.
Mask RemoveSmallComponents(const Mask& a, int64_t min_area,
                           Connectivity connectivity = Connectivity::k8);

}  // namespace umbra::image
