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
  const int n = static_cast<int>(hull.size());
  if (n < 3) return;
  int top = 0, bottom = 0;
  for (int i = 1; i < n; ++i) {
    if (hull[i].y() < hull[top].y()) top = i;
    if (hull[i].y() > hull[bottom].y()) bottom = i;
  }
  // Rows whose centre line lies inside [ymin, ymax], clipped to the image.
  const int y0 = std::max(0, static_cast<int>(std::ceil(hull[top].y())));
  const int y1 = std::min(out->height() - 1, static_cast<int>(std::floor(hull[bottom].y())));
  if (y0 > y1) return;
  // Two chains from top to bottom: one walking forwards through the vertex list, one backwards.
  // Each keeps its current edge (a, b) with a.y <= y <= b.y.
  struct Chain {
    int a, b, step;
  };
  Chain c1{top, (top + 1) % n, 1}, c2{top, (top + n - 1) % n, n - 1};
  auto advance = [&](Chain& c, float y) {
    while ((hull[c.b].y() < y || hull[c.b].y() == hull[c.a].y()) && c.b != bottom) {
      c.a = c.b;
      c.b = (c.b + c.step) % n;
    }
  };
  auto x_at = [&](const Chain& c, float y) {
    const Eigen::Vector2f& a = hull[c.a];
    const Eigen::Vector2f& b = hull[c.b];
    const float dy = b.y() - a.y();
    if (dy <= 0) return a.x();
    return a.x() + (y - a.y()) * (b.x() - a.x()) / dy;
  };
  for (int y = y0; y <= y1; ++y) {
    const float fy = static_cast<float>(y);
    advance(c1, fy);
    advance(c2, fy);
    float l = x_at(c1, fy), r = x_at(c2, fy);
    if (l > r) std::swap(l, r);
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
    if (count == 0) {
      part_pieces_[part].second = part_pieces_[part].first;
      continue;
    }
    // Slice boundaries within the part (vertices of a slice are contiguous). The part's first
    // and last vertices are its cap vertices (surface.h: caps close the end rings).
    std::vector<int> starts;
    for (int v = first; v < first + count; ++v)
      if (v == first || vertex_slice[v] != vertex_slice[v - 1]) starts.push_back(v);
    starts.push_back(first + count);
    const int slices = static_cast<int>(starts.size()) - 1;
    const int bottom_cap = first, top_cap = first + count - 1;
    auto add_slice_runs = [&](int s) {
      int v0 = starts[s], v1 = starts[s + 1];
      if (v0 == bottom_cap) {
        runs_.push_back({v0, 1});
        ++v0;
      }
      const bool top = v1 - 1 == top_cap;
      if (top) --v1;
      if (v1 > v0) runs_.push_back({v0, v1 - v0});
      if (top) runs_.push_back({top_cap, 1});
    };
    auto add_piece = [&](int s0, int s1) {
      Piece piece{part, starts[s0], starts[s1 + 1] - starts[s0], static_cast<int>(runs_.size()), 0};
      for (int s = s0; s <= s1; ++s) add_slice_runs(s);
      piece.num_runs = static_cast<int>(runs_.size()) - piece.first_run;
      pieces_.push_back(piece);
    };
    if (slices == 1) add_piece(0, 0);
    for (int s = 0; s + 1 < slices; ++s) add_piece(s, s + 1);
    part_pieces_[part].second = static_cast<int>(pieces_.size());
  }
}

void SilhouetteRenderer::PieceHull(const Piece& piece, RenderScratch& scratch) const {
  auto& pts = scratch.points;
  auto& ends = scratch.run_ends;
  pts.clear();
  ends.clear();
  bool monotone = true;
  auto uv = [&](int v) { return Eigen::Vector2f(scratch.uv[2 * v], scratch.uv[2 * v + 1]); };
  for (int r = piece.first_run; r < piece.first_run + piece.num_runs; ++r) {
    const Run& run = runs_[r];
    const int n = run.num_vertices;
    if (n < 3) {
      for (int k = 0; k < n; ++k) {
        pts.push_back(uv(run.first_vertex + k));
        ends.push_back(static_cast<int>(pts.size()));
      }
      continue;
    }
    int imin = 0, imax = 0;
    for (int k = 1; k < n; ++k) {
      const float x = scratch.uv[2 * (run.first_vertex + k)];
      if (x < scratch.uv[2 * (run.first_vertex + imin)]) imin = k;
      if (x > scratch.uv[2 * (run.first_vertex + imax)]) imax = k;
    }
    for (int step : {1, n - 1}) {  // forwards and backwards from the leftmost to the rightmost
      float last_x = -1e30f;
      for (int k = imin;; k = (k + step) % n) {
        const Eigen::Vector2f p = uv(run.first_vertex + k);
        monotone &= p.x() >= last_x;
        last_x = p.x();
        pts.push_back(p);
        if (k == imax) break;
      }
      ends.push_back(static_cast<int>(pts.size()));
    }
  }
  const auto less = [](const Eigen::Vector2f& a, const Eigen::Vector2f& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  };
  if (!monotone) {
    ConvexHull(pts, &scratch.hull);
    return;
  }
  // Merge the sorted runs pairwise (linear in the number of points per round).
  auto& merged = scratch.merged;
  auto& new_ends = scratch.new_run_ends;
  while (ends.size() > 1) {
    merged.resize(pts.size());
    new_ends.clear();
    int begin = 0;
    size_t i = 0;
    for (; i + 1 < ends.size(); i += 2) {
      std::merge(pts.begin() + begin, pts.begin() + ends[i], pts.begin() + ends[i],
                 pts.begin() + ends[i + 1], merged.begin() + begin, less);
      begin = ends[i + 1];
      new_ends.push_back(begin);
    }
    if (i < ends.size()) {
      std::copy(pts.begin() + begin, pts.begin() + ends[i], merged.begin() + begin);
      new_ends.push_back(ends[i]);
    }
    pts.swap(merged);
    ends.swap(new_ends);
  }
  // Andrew's monotone chain on the sorted points.
  auto& h = scratch.hull;
  h.resize(2 * pts.size() + 1);
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && Cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && Cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  h.resize(k > 1 ? k - 1 : k);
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
      bool visible = true;
      for (int v = piece.first_vertex; v < piece.first_vertex + piece.num_vertices; ++v)
        visible &= scratch.depth[v] > kNearMm;
      if (!visible) continue;
      PieceHull(piece, scratch);
      FillConvexPolygon(scratch.hull, scratch, out);
    }
  }
  out->Normalize();
}

}  // namespace umbra::render
