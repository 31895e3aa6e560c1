#include "umbra/image/components.h"

#include <algorithm>
#include <climits>

#include "umbra/image/mask_builder.h"

namespace umbra::image {
namespace {

int32_t Find(std::vector<int32_t>& parent, int32_t i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];  // path halving
    i = parent[i];
  }
  return i;
}

// The root of each run is the smallest run index of its component (the first in row order).
void Unite(std::vector<int32_t>& parent, int32_t i, int32_t j) {
  i = Find(parent, i);
  j = Find(parent, j);
  if (i < j) {
    parent[j] = i;
  } else if (j < i) {
    parent[i] = j;
  }
}

// Component id (0, 1, ... in order of first run) of every run, in row-major run order.
std::vector<int32_t> LabelRuns(const Mask& a, Connectivity connectivity, int32_t* num) {
  const int32_t n = static_cast<int32_t>(a.num_runs());
  std::vector<int32_t> parent(static_cast<size_t>(n));
  for (int32_t i = 0; i < n; ++i) parent[i] = i;
  // Runs [p0, p0 + |prev|) of the previous row touch run j of this row when they overlap, or
  // for 8-connectivity also when they meet diagonally.
  const int32_t reach = connectivity == Connectivity::k8 ? 1 : 0;
  int32_t p0 = 0, c0 = 0;
  std::span<const Span> prev;
  for (int y = 0; y < a.height(); ++y) {
    const std::span<const Span> cur = a.Row(y);
    size_t i = 0, j = 0;
    while (i < prev.size() && j < cur.size()) {
      if (prev[i].x0 < cur[j].x1 + reach && cur[j].x0 < prev[i].x1 + reach) {
        Unite(parent, p0 + static_cast<int32_t>(i), c0 + static_cast<int32_t>(j));
      }
      if (prev[i].x1 < cur[j].x1) {
        ++i;
      } else {
        ++j;
      }
    }
    p0 = c0;
    c0 += static_cast<int32_t>(cur.size());
    prev = cur;
  }
  std::vector<int32_t> label(static_cast<size_t>(n));
  *num = 0;
  for (int32_t i = 0; i < n; ++i) {
    const int32_t root = Find(parent, i);
    label[i] = root == i ? (*num)++ : label[root];  // root <= i is labelled already
  }
  return label;
}

}  // namespace

std::vector<Component> Components(const Mask& a, Connectivity connectivity) {
  int32_t num = 0;
  const std::vector<int32_t> label = LabelRuns(a, connectivity, &num);
  struct Extent {
    int x0 = INT_MAX, x1 = INT_MIN, y0 = INT_MAX, y1 = INT_MIN;
  };
  std::vector<Component> comps(static_cast<size_t>(num));
  std::vector<Extent> ext(static_cast<size_t>(num));
  size_t k = 0;
  for (int y = 0; y < a.height(); ++y) {
    for (const Span& r : a.Row(y)) {
      const int32_t c = label[k++];
      comps[c].area += r.length();
      Extent& e = ext[c];
      e.x0 = std::min(e.x0, r.x0);
      e.x1 = std::max(e.x1, r.x1);
      e.y0 = std::min(e.y0, y);
      e.y1 = std::max(e.y1, y);
    }
  }
  for (size_t c = 0; c < comps.size(); ++c) {
    comps[c].box = cv::Rect(ext[c].x0, ext[c].y0, ext[c].x1 - ext[c].x0, ext[c].y1 - ext[c].y0 + 1);
  }
  return comps;
}

Mask RemoveSmallComponents(const Mask& a, int64_t min_area, Connectivity connectivity) {
  if (min_area <= 1) return a;
  int32_t num = 0;
  const std::vector<int32_t> label = LabelRuns(a, connectivity, &num);
  std::vector<int64_t> area(static_cast<size_t>(num), 0);
  size_t k = 0;
  for (int y = 0; y < a.height(); ++y) {
    for (const Span& r : a.Row(y)) area[label[k++]] += r.length();
  }
  MaskBuilder out(a.width(), a.height(), a.num_runs());
  k = 0;
  for (int y = 0; y < a.height(); ++y) {
    for (const Span& r : a.Row(y)) {
      if (area[label[k++]] >= min_area) out.Push(r.x0, r.x1);
    }
    out.EndRow();
  }
  return out.Finish();
}

}  // namespace umbra::image
