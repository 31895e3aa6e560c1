// Internal to umbra/image: builds a Mask row by row in canonical form.
#pragma once

#include <algorithm>
#include <utility>

#include "umbra/image/mask.h"
#include "umbra/util/error.h"

namespace umbra::image {

class MaskBuilder {
 public:
  // Rows are appended in order 0..height-1; `reserve` runs are preallocated.
  MaskBuilder(int width, int height, size_t reserve = 0) {
    mask_.width_ = width;
    mask_.height_ = height;
    mask_.runs_.reserve(reserve);
    mask_.row_start_.reserve(static_cast<size_t>(height) + 1);
  }

  // Appends [x0, x1) to the current row. Spans must come sorted by x0; overlapping or adjacent
  // spans are merged, empty ones dropped.
  void Push(int32_t x0, int32_t x1) {
    if (x0 >= x1) return;
    std::vector<Span>& runs = mask_.runs_;
    if (runs.size() > static_cast<size_t>(mask_.row_start_.back()) && x0 <= runs.back().x1) {
      runs.back().x1 = std::max(runs.back().x1, x1);
    } else {
      runs.push_back({x0, x1});
    }
  }
  // Appends a run known to start after the previous one's end + 1 (canonical already).
  void Append(int32_t x0, int32_t x1) { mask_.runs_.push_back({x0, x1}); }
  void EndRow() { mask_.row_start_.push_back(static_cast<int32_t>(mask_.runs_.size())); }
  // Ends all remaining rows (they stay empty).
  Mask Finish() {
    while (mask_.row_start_.size() < static_cast<size_t>(mask_.height_) + 1) EndRow();
    UMBRA_CHECK(mask_.row_start_.size() == static_cast<size_t>(mask_.height_) + 1,
                "MaskBuilder: more rows than the height");
    return std::move(mask_);
  }

 private:
  Mask mask_;
};

}  // namespace umbra::image
