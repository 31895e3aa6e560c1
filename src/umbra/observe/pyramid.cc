#include "umbra/observe/pyramid.h"

#include <algorithm>
#include <vector>

#include "umbra/image/row_spans.h"
#include "umbra/util/error.h"

namespace umbra::observe {

camera::Camera HalfCamera(const camera::Camera& c) {
  Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
  k(0, 0) = c.fx() / 2;
  k(1, 1) = c.fy() / 2;
  k(0, 2) = (c.cx() + 0.5) / 2 - 0.5;
  k(1, 2) = (c.cy() + 0.5) / 2 - 0.5;
  return camera::Camera(c.name(), c.width() / 2, c.height() / 2, k, c.distortion(), c.rotation(),
                        c.translation());
}

camera::Rig HalfRig(const camera::Rig& rig) {
  std::vector<camera::Camera> cameras;
  cameras.reserve(rig.size());
  for (const camera::Camera& c : rig) cameras.push_back(HalfCamera(c));
  return camera::Rig(std::move(cameras));
}

image::Mask HalfMask(const image::Mask& mask, int min_set) {
  UMBRA_CHECK(min_set >= 1 && min_set <= 4, "HalfMask needs 1 to 4 of the 4 pixels");
  const int width = mask.width() / 2, height = mask.height() / 2;
  image::RowSpans spans;
  spans.Reset(width, height);
  std::vector<uint8_t> count(width + 1, 0);
  for (int y = 0; y < height; ++y) {
    int lo = width, hi = 0;  // the half pixels touched in this row pair
    for (int r = 2 * y; r <= 2 * y + 1; ++r)
      for (const image::Span& s : mask.Row(r)) {
        const int x1 = std::min(s.x1, 2 * width);
        for (int x = s.x0; x < x1; ++x) ++count[x >> 1];
        if (s.x0 < x1) {
          lo = std::min(lo, s.x0 >> 1);
          hi = std::max(hi, (x1 - 1) >> 1);
        }
      }
    for (int x = lo; x <= hi;) {
      if (count[x] < min_set) {
        count[x++] = 0;
        continue;
      }
      const int x0 = x;
      while (x <= hi && count[x] >= min_set) count[x++] = 0;
      spans.Add(y, x0, x);
    }
  }
  return image::Mask::FromSpans(spans);
}

}  // namespace umbra::observe
