#include "umbra/render/silhouette.h"

#include <algorithm>
#include <cmath>

namespace umbra::render {
namespace {

constexpr float kNearMm = 10.0f;

float Cross(const Eigen::Vector2f& o, const Eigen::Vector2f& a, const Eigen::Vector2f& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

}  // namespace

void ConvexHull(std::vector<Eigen::Vector2f>& p, std::vector<Eigen::Vector2f>* hull) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2f& a, const Eigen::Vector2f& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  hull->resize(2 * p.size() + 1);
  auto& h = *hull;
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {  // lower hull
    while (k >= 2 && Cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i-- > 0;) {  // upper hull
    while (k >= t && Cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k > 1 ? k - 1 : k);
}

void FillConvexPolygon(const std::vector<Eigen::Vector2f>& hull, RenderScratch& scratch,
                       image::RowSpans* out) {
  if (hull.size() < 3) return;
  float ymin_f = hull[0].y(), ymax_f = hull[0].y();
  for (const auto& v : hull) {
    ymin_f = std::min(ymin_f, v.y());
    ymax_f = std::max(ymax_f, v.y());
  }
  // Rows whose centre line y lies inside [ymin, ymax], clipped to the image.
  const int y0 = std::max(0, static_cast<int>(std::ceil(ymin_f)));
  const int y1 = std::min(out->height() - 1, static_cast<int>(std::floor(ymax_f)));
  if (y0 > y1) return;
  const int rows = y1 - y0 + 1;
  scratch.left.assign(rows, 1e30f);
  scratch.right.assign(rows, -1e30f);
  const size_t n = hull.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2f& a = hull[i];
    const Eigen::Vector2f& b = hull[(i + 1) % n];
    const float lo = std::min(a.y(), b.y()), hi = std::max(a.y(), b.y());
    const int ya = std::max(y0, static_cast<int>(std::ceil(lo)));
    const int yb = std::min(y1, static_cast<int>(std::floor(hi)));
    if (ya > yb) continue;
    const float dy = b.y() - a.y();
    const float slope = dy != 0 ? (b.x() - a.x()) / dy : 0.0f;
    for (int y = ya; y <= yb; ++y) {
      const float x = dy != 0 ? a.x() + (y - a.y()) * slope : std::min(a.x(), b.x());
      const float x_other = dy != 0 ? x : std::max(a.x(), b.x());
      float& l = scratch.left[y - y0];
      float& r = scratch.right[y - y0];
      l = std::min(l, x);
      r = std::max(r, x_other);
    }
  }
  for (int y = y0; y <= y1; ++y) {
    const float l = scratch.left[y - y0], r = scratch.right[y - y0];
    if (l > r) continue;
    // Pixel centres x with l <= x <= r: [ceil(l), floor(r)], as a half-open span.
    out->Add(y, static_cast<int>(std::ceil(l)), static_cast<int>(std::floor(r)) + 1);
  }
}

SilhouetteRenderer::SilhouetteRenderer(const body::SurfaceTemplate& layout) {
  const auto& vertex_slice = layout.vertex_slice();
  for (int part = 0; part < body::kNumParts; ++part) {
    const int first = layout.part_first_vertex(part);
    const int count = layout.part_num_vertices(part);
    part_pieces_[part].first = static_cast<int>(pieces_.size());
    // Slice boundaries within the part (vertices of a slice are contiguous).
    std::vector<int> starts;
    for (int v = first; v < first + count; ++v)
      if (v == first || vertex_slice[v] != vertex_slice[v - 1]) starts.push_back(v);
    starts.push_back(first + count);
    const int slices = static_cast<int>(starts.size()) - 1;
    if (slices == 1) pieces_.push_back({part, starts[0], starts[1] - starts[0]});
    for (int s = 0; s + 1 < slices; ++s)
      pieces_.push_back({part, starts[s], starts[s + 2] - starts[s]});
    part_pieces_[part].second = static_cast<int>(pieces_.size());
  }
}

void SilhouetteRenderer::Render(const camera::Camera& camera,
                                const std::vector<Eigen::Vector3f>& world_vertices,
                                const body::PartMask& parts, RenderScratch& scratch,
                                image::RowSpans* out) const {
  out->Reset(camera.width(), camera.height());
  const size_t n = world_vertices.size();
  scratch.xyz.resize(3 * n);
  scratch.uv.resize(2 * n);
  scratch.depth.resize(n);
  // Project the vertices of the drawn parts only (parts own contiguous vertex ranges).
  for (int part = 0; part < body::kNumParts; ++part) {
    if (!parts.test(part)) continue;
    const auto [first_piece, end_piece] = part_pieces_[part];
    if (first_piece == end_piece) continue;
    const int v0 = pieces_[first_piece].first_vertex;
    const int v1 = pieces_[end_piece - 1].first_vertex + pieces_[end_piece - 1].num_vertices;
    for (int v = v0; v < v1; ++v) {
      scratch.xyz[3 * v] = world_vertices[v].x();
      scratch.xyz[3 * v + 1] = world_vertices[v].y();
      scratch.xyz[3 * v + 2] = world_vertices[v].z();
    }
    camera.ProjectMany(scratch.xyz.data() + 3 * v0, v1 - v0, scratch.uv.data() + 2 * v0,
                       scratch.depth.data() + v0);
  }
  for (int part = 0; part < body::kNumParts; ++part) {
    if (!parts.test(part)) continue;
    for (int i = part_pieces_[part].first; i < part_pieces_[part].second; ++i) {
      const Piece& piece = pieces_[i];
      scratch.points.clear();
      bool visible = true;
      for (int v = piece.first_vertex; v < piece.first_vertex + piece.num_vertices; ++v) {
        if (!(scratch.depth[v] > kNearMm)) {
          visible = false;
          break;
        }
        scratch.points.emplace_back(scratch.uv[2 * v], scratch.uv[2 * v + 1]);
      }
      if (!visible) continue;
      ConvexHull(scratch.points, &scratch.hull);
      FillConvexPolygon(scratch.hull, scratch, out);
    }
  }
  out->Normalize();
}

}  // namespace umbra::render
