#include "umbra/render/triangle_index.h"

#include <algorithm>
#include <limits>

#include "umbra/render/triangle_raster.h"
#include "umbra/util/error.h"

namespace umbra::render {

void TriangleIndexImage::Resize(int width, int height) {
  UMBRA_CHECK(width >= 0 && height >= 0, "negative image size");
  width_ = width;
  height_ = height;
  index_.assign(static_cast<size_t>(width) * height, kNoTriangle);
  depth_.assign(index_.size(), std::numeric_limits<float>::infinity());
  bounds_ = cv::Rect();
}

void TriangleIndexImage::Clear() {
  for (int y = bounds_.y; y < bounds_.y + bounds_.height; ++y) {
    const size_t row = static_cast<size_t>(y) * width_;
    std::fill_n(index_.begin() + row + bounds_.x, bounds_.width, kNoTriangle);
    std::fill_n(depth_.begin() + row + bounds_.x, bounds_.width,
                std::numeric_limits<float>::infinity());
  }
  bounds_ = cv::Rect();
}

std::int64_t TriangleIndexImage::Count() const {
  std::int64_t n = 0;
  for (int y = bounds_.y; y < bounds_.y + bounds_.height; ++y)
    for (int x = bounds_.x; x < bounds_.x + bounds_.width; ++x) n += at(x, y) != kNoTriangle;
  return n;
}

cv::Mat TriangleIndexImage::ToMat() const {
  cv::Mat m(height_, width_, CV_32S);
  std::copy(index_.begin(), index_.end(), m.ptr<std::int32_t>());
  return m;
}

void TriangleIndexImage::Draw(const float* uv0, const float* uv1, const float* uv2, float z0,
                              float z1, float z2, std::int32_t id) {
  const ScreenPoint a{uv0[0], uv0[1], z0}, b{uv1[0], uv1[1], z1}, c{uv2[0], uv2[1], z2};
  int x0 = width_, y0 = height_, x1 = -1, y1 = -1;
  RasterizeTriangle(a, b, c, width_, height_, [&](int x, int y, float z, float, float, float) {
    const size_t i = static_cast<size_t>(y) * width_ + x;
    if (!(z < depth_[i])) return;
    depth_[i] = z;
    index_[i] = id;
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
  });
  if (x1 < 0) return;
  const cv::Rect drawn(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
  bounds_ = bounds_.area() == 0 ? drawn : (bounds_ | drawn);
}

void RenderTriangleIndex(const camera::Camera& camera, const std::vector<Eigen::Vector3f>& world,
                         const body::SurfaceMesh& surface, const body::PartMask& parts,
                         TriangleIndexImage& out, TriangleIndexScratch& scratch) {
  UMBRA_CHECK(out.width() == camera.width() && out.height() == camera.height(),
              "triangle-index image and camera differ in size");
  const body::SurfaceTemplate& layout = body::SurfaceTemplate::Get();
  for (int part = 0; part < body::kNumParts; ++part) {
    if (!parts.test(part)) continue;
    const int v0 = layout.part_first_vertex(part), nv = layout.part_num_vertices(part);
    if (nv == 0) continue;
    scratch.uv.resize(2 * nv);
    scratch.depth.resize(nv);
    camera.ProjectMany(world[v0].data(), nv, scratch.uv.data(), scratch.depth.data());
    const int t0 = layout.part_first_triangle(part), nt = layout.part_num_triangles(part);
    for (int t = t0; t < t0 + nt; ++t) {
      const Eigen::Vector3i& tri = surface.triangles[t];
      const int a = tri[0] - v0, b = tri[1] - v0, c = tri[2] - v0;
      if (scratch.depth[a] < kNearPlaneMm || scratch.depth[b] < kNearPlaneMm ||
          scratch.depth[c] < kNearPlaneMm)
        continue;
      out.Draw(&scratch.uv[2 * a], &scratch.uv[2 * b], &scratch.uv[2 * c], scratch.depth[a],
               scratch.depth[b], scratch.depth[c], t);
    }
  }
}

int TrianglePart(int triangle) {
  const body::SurfaceTemplate& layout = body::SurfaceTemplate::Get();
  for (int part = 0; part < body::kNumParts; ++part)
    if (triangle >= layout.part_first_triangle(part) &&
        triangle < layout.part_first_triangle(part) + layout.part_num_triangles(part))
      return part;
  return -1;
}

}  // namespace umbra::render
