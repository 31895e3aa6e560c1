#include "umbra/render/silhouette.h"

#include <algorithm>
#include <cmath>

#include "umbra/util/error.h"

namespace umbra::render {
namespace {

constexpr float kNearMm = 10.0f;
// Limits of a piece's structure (checked when the renderer is built).
constexpr int kMaxRuns = 4;    // cap + two rings + cap
constexpr int kMaxChain = 40;  // vertices on one side of a ring, plus one

// ceil and floor without a libm call (no SSE4.1 rounding at the baseline x86-64 target).
inline int FastCeil(float x) {
  const int i = static_cast<int>(x);
  return i + (x > static_cast<float>(i));
}
inline int FastFloor(float x) {
  const int i = static_cast<int>(x);
  return i - (x < static_cast<float>(i));
}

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

void FillConvexPolygon(const std::vector<Point2>& hull, image::RowSpans* out) {
  const int n = static_cast<int>(hull.size());
  if (n < 3) return;
  int top = 0, bottom = 0;
  for (int i = 1; i < n; ++i) {
    if (hull[i].y < hull[top].y) top = i;
    if (hull[i].y > hull[bottom].y) bottom = i;
  }
  // Rows whose centre line lies inside [ymin, ymax], clipped to the image.
  const int y0 = std::max(0, FastCeil(hull[top].y));
  const int y1 = std::min(out->height() - 1, FastFloor(hull[bottom].y));
  if (y0 > y1) return;
  // Two chains from top to bottom: one walking forwards through the vertex list, one backwards.
  // Each keeps its current edge (a, b) with a.y <= y <= b.y.
  struct Chain {
    int a, b, step;
    float slope;
  };
  auto slope = [&](int a, int b) {
    const float dy = hull[b].y - hull[a].y;
    return dy > 0 ? (hull[b].x - hull[a].x) / dy : 0.0f;
  };
  Chain c1{top, (top + 1) % n, 1, 0}, c2{top, (top + n - 1) % n, n - 1, 0};
  c1.slope = slope(c1.a, c1.b);
  c2.slope = slope(c2.a, c2.b);
  auto advance = [&](Chain& c, float y) {
    bool moved = false;
    while ((hull[c.b].y < y || hull[c.b].y == hull[c.a].y) && c.b != bottom) {
      c.a = c.b;
      c.b += c.step;
      if (c.b >= n) c.b -= n;
      moved = true;
    }
    if (moved) c.slope = slope(c.a, c.b);
  };
  for (int y = y0; y <= y1; ++y) {
    const float fy = static_cast<float>(y);
    advance(c1, fy);
    advance(c2, fy);
    float l = hull[c1.a].x + (fy - hull[c1.a].y) * c1.slope;
    float r = hull[c2.a].x + (fy - hull[c2.a].y) * c2.slope;
    if (l > r) std::swap(l, r);
    // Pixel centres x with l <= x <= r: [ceil(l), floor(r)], as a half-open span.
    out->Add(y, FastCeil(l), FastFloor(r) + 1);
  }
}

void FillConvexPolygon(const std::vector<Eigen::Vector2f>& hull, RenderScratch& scratch,
                       image::RowSpans* out) {
  scratch.poly.clear();
  for (const auto& p : hull) scratch.poly.push_back({p.x(), p.y()});
  FillConvexPolygon(scratch.poly, out);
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
      UMBRA_CHECK(piece.num_runs <= kMaxRuns, "a surface piece has more than 4 vertex runs");
      for (int r = piece.first_run; r < piece.first_run + piece.num_runs; ++r)
        UMBRA_CHECK(runs_[r].num_vertices < kMaxChain, "a surface ring is too large");
      pieces_.push_back(piece);
    };
    if (slices == 1) add_piece(0, 0);
    for (int s = 0; s + 1 < slices; ++s) add_piece(s, s + 1);
    part_pieces_[part].second = static_cast<int>(pieces_.size());
  }
}

void SilhouetteRenderer::PieceHull(const Piece& piece, RenderScratch& scratch) const {
  // The lower hull of a union of convex polygons is the lower hull of their lower chains (a
  // supporting line of the union supports the polygon it touches), likewise the upper hull.
  // Each ring contributes its two x-monotone chains, already sorted by x; the chains of a
  // piece are merged on the fly while Andrew's monotone chain consumes them: no sorting, no
  // intermediate buffers.
  const float* uv = scratch.uv.data();
  struct Chains {
    Point2 lower[kMaxChain], upper[kMaxChain];
    int num_lower = 0, num_upper = 0;
  };
  Chains chains[kMaxRuns];
  int num_chains = 0;
  bool monotone = true;
  for (int r = piece.first_run; r < piece.first_run + piece.num_runs; ++r) {
    const Run& run = runs_[r];
    const int n = run.num_vertices;
    const float* p = uv + 2 * run.first_vertex;
    Chains& c = chains[num_chains++];
    if (n < 3) {
      for (int k = 0; k < n; ++k)
        c.lower[c.num_lower++] = c.upper[c.num_upper++] = {p[2 * k], p[2 * k + 1]};
      continue;
    }
    int imin = 0, imax = 0;
    float area = 0;
    for (int k = 0; k < n; ++k) {
      if (p[2 * k] < p[2 * imin]) imin = k;
      if (p[2 * k] > p[2 * imax]) imax = k;
      const int q = k + 1 < n ? k + 1 : 0;
      area += p[2 * k] * p[2 * q + 1] - p[2 * q] * p[2 * k + 1];
    }
    // Counter-clockwise (area > 0): forwards from the leftmost vertex runs along the lower side.
    Point2* forward = area > 0 ? c.lower : c.upper;
    Point2* backward = area > 0 ? c.upper : c.lower;
    int nf = 0, nb = 0;
    for (int k = imin;; k = k + 1 < n ? k + 1 : 0) {
      forward[nf++] = {p[2 * k], p[2 * k + 1]};
      if (k == imax) break;
    }
    for (int k = imin;; k = k > 0 ? k - 1 : n - 1) {
      backward[nb++] = {p[2 * k], p[2 * k + 1]};
      if (k == imax) break;
    }
    for (int k = 1; k < nf; ++k) monotone &= forward[k].x >= forward[k - 1].x;
    for (int k = 1; k < nb; ++k) monotone &= backward[k].x >= backward[k - 1].x;
    c.num_lower = area > 0 ? nf : nb;
    c.num_upper = area > 0 ? nb : nf;
  }
  auto& h = scratch.poly;
  if (!monotone) {  // a ring seen edge-on: fall back to the general hull
    scratch.points.clear();
    for (int i = 0; i < num_chains; ++i) {
      for (int k = 0; k < chains[i].num_lower; ++k)
        scratch.points.emplace_back(chains[i].lower[k].x, chains[i].lower[k].y);
      for (int k = 0; k < chains[i].num_upper; ++k)
        scratch.points.emplace_back(chains[i].upper[k].x, chains[i].upper[k].y);
    }
    ConvexHull(scratch.points, &scratch.hull);
    h.clear();
    for (const auto& q : scratch.hull) h.push_back({q.x(), q.y()});
    return;
  }
  auto cross = [](const Point2& o, const Point2& a, const Point2& b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  int total = 0;
  for (int i = 0; i < num_chains; ++i) total += chains[i].num_lower + chains[i].num_upper;
  if (static_cast<int>(h.size()) < total + 2) h.resize(total + 2);
  Point2* out = h.data();
  int k = 0;
  // Lower hull: ascending x over the lower chains.
  int at[kMaxRuns] = {};
  for (;;) {
    int best = -1;
    for (int i = 0; i < num_chains; ++i)
      if (at[i] < chains[i].num_lower &&
          (best < 0 || chains[i].lower[at[i]].x < chains[best].lower[at[best]].x))
        best = i;
    if (best < 0) break;
    const Point2 q = chains[best].lower[at[best]++];
    while (k >= 2 && cross(out[k - 2], out[k - 1], q) <= 0) --k;
    out[k++] = q;
  }
  // Upper hull: descending x over the upper chains.
  const int t = k + 1;
  for (int i = 0; i < num_chains; ++i) at[i] = chains[i].num_upper - 1;
  for (;;) {
    int best = -1;
    for (int i = 0; i < num_chains; ++i)
      if (at[i] >= 0 && (best < 0 || chains[i].upper[at[i]].x > chains[best].upper[at[best]].x))
        best = i;
    if (best < 0) break;
    const Point2 q = chains[best].upper[at[best]--];
    while (k >= t && cross(out[k - 2], out[k - 1], q) <= 0) --k;
    out[k++] = q;
  }
  h.resize(k > 1 ? k - 1 : k);  // the last point repeats the first
}

void SilhouetteRenderer::RenderPart(const camera::Camera& camera,
                                    const std::vector<Eigen::Vector3f>& world_vertices, int part,
                                    RenderScratch& scratch, image::RowSpans* out) const {
  const auto [first_piece, end_piece] = part_pieces_[part];
  if (first_piece == end_piece) return;
  const int v0 = pieces_[first_piece].first_vertex;
  const int v1 = pieces_[end_piece - 1].first_vertex + pieces_[end_piece - 1].num_vertices;
  const size_t n = world_vertices.size();
  if (scratch.xyz.size() < 3 * n) {
    scratch.xyz.resize(3 * n);
    scratch.uv.resize(2 * n);
    scratch.depth.resize(n);
  }
  for (int v = v0; v < v1; ++v) {
    scratch.xyz[3 * v] = world_vertices[v].x();
    scratch.xyz[3 * v + 1] = world_vertices[v].y();
    scratch.xyz[3 * v + 2] = world_vertices[v].z();
  }
  camera.ProjectMany(scratch.xyz.data() + 3 * v0, v1 - v0, scratch.uv.data() + 2 * v0,
                     scratch.depth.data() + v0);
  for (int i = first_piece; i < end_piece; ++i) {
    const Piece& piece = pieces_[i];
    bool visible = true;
    for (int v = piece.first_vertex; v < piece.first_vertex + piece.num_vertices; ++v)
      visible &= scratch.depth[v] > kNearMm;
    if (!visible) continue;
    PieceHull(piece, scratch);
    FillConvexPolygon(scratch.poly, out);
  }
}

void SilhouetteRenderer::Render(const camera::Camera& camera,
                                const std::vector<Eigen::Vector3f>& world_vertices,
                                const body::PartMask& parts, RenderScratch& scratch,
                                image::RowSpans* out) const {
  out->Reset(camera.width(), camera.height());
  for (int part = 0; part < body::kNumParts; ++part)
    if (parts.test(part)) RenderPart(camera, world_vertices, part, scratch, out);
  out->Normalize();
}

void SilhouetteRenderer::RenderCached(const camera::Camera& camera, body::PoseState& state,
                                      const body::PartMask& parts, PartSpanCache& cache,
                                      RenderScratch& scratch, image::RowSpans* out) const {
  if (cache.state != &state || cache.spans[0].width() != camera.width() ||
      cache.spans[0].height() != camera.height()) {
    cache.state = &state;
    for (int part = 0; part < body::kNumParts; ++part) {
      cache.spans[part].Reset(camera.width(), camera.height());
      cache.version[part] = ~std::uint64_t{0};
    }
  }
  const std::vector<Eigen::Vector3f>* vertices = nullptr;
  out->Reset(camera.width(), camera.height());
  for (int part = 0; part < body::kNumParts; ++part) {
    if (!parts.test(part)) continue;
    if (cache.version[part] != state.part_version(part)) {
      if (!vertices) vertices = &state.WorldVertices();
      cache.spans[part].Clear();
      RenderPart(camera, *vertices, part, scratch, &cache.spans[part]);
      cache.version[part] = state.part_version(part);
    }
    out->Append(cache.spans[part]);
  }
  out->Normalize();
}

}  // namespace umbra::render
