#include "umbra/render/silhouette.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "umbra/util/error.h"

namespace umbra::render {
namespace {

constexpr float kNearMm = 10.0f;
// Limits of a piece's structure (checked when the renderer is built).
constexpr int kMaxRing = 64;  // vertices of a ring (checked when the renderer is built)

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

namespace {

// Rows per block of ConvexRowBounds: one AVX2 register of floats (two SSE ones).
constexpr int kRowBlock = 8;

// The pixel-centre bounds [lo, hi] of a convex polygon on the rows y0 .. y0 + rows - 1: the
// polygon is the intersection of its edges' half-planes, so on each row lo is the largest x of
// the edges facing left and hi the smallest of those facing right. Every edge is evaluated on
// every row: no per-edge row ranges, so no branches that depend on the data (a piece's hull has
// only about a dozen edges and rows at tracking resolutions, and mispredicted branches cost more
// than the extra arithmetic). Rows go in whole blocks of kRowBlock held in registers across the
// edges (a loop over `rows` left a scalar remainder of up to 7 rows per edge, most of the work
// for a 15-row piece), so lo and hi must have room for `rows` rounded up to a whole block.
// `edges` has room for 4 n floats.
__attribute__((target_clones("avx2", "default"))) void ConvexRowBounds(const Point2* h, int n,
                                                                       float orientation, int y0,
                                                                       int rows, float* lo,
                                                                       float* hi, float* edges) {
  // Each edge as x = x0 + r * slope on row y0 + r, by the side it bounds.
  float *left_x0 = edges, *left_slope = edges + n, *right_x0 = edges + 2 * n,
        *right_slope = edges + 3 * n;
  int num_left = 0, num_right = 0;
  for (int i = 0; i < n; ++i) {
    const Point2 a = h[i], b = h[i + 1 == n ? 0 : i + 1];
    // Inside is left of a -> b for positive orientation: ex (y - ay) - ey (x - ax) >= 0.
    const float ex = (b.x - a.x) * orientation, ey = (b.y - a.y) * orientation;
    // A horizontal edge bounds only the rows, as the top or bottom of a convex polygon.
    if (std::abs(ey) < 1e-6f) continue;
    const float slope = ex / ey;
    const float x0 = a.x + (static_cast<float>(y0) - a.y) * slope;
    if (ey > 0) {  // x <= ax + (y - ay) ex / ey
      right_x0[num_right] = x0;
      right_slope[num_right++] = slope;
    } else {
      left_x0[num_left] = x0;
      left_slope[num_left++] = slope;
    }
  }
  // GCC vector extensions: the compiler does not vectorise the same loop over an array of 8.
  typedef float Block __attribute__((vector_size(kRowBlock * sizeof(float))));
  Block row;
  for (int k = 0; k < kRowBlock; ++k) row[k] = static_cast<float>(k);
  for (int r0 = 0; r0 < rows; r0 += kRowBlock, row += static_cast<float>(kRowBlock)) {
    Block l = Block{} - 1.0f, u = Block{} + 1e30f;
    for (int e = 0; e < num_left; ++e) {
      const Block x = left_x0[e] + row * left_slope[e];
      l = l < x ? x : l;
    }
    for (int e = 0; e < num_right; ++e) {
      const Block x = right_x0[e] + row * right_slope[e];
      u = x < u ? x : u;
    }
    std::memcpy(lo + r0, &l, sizeof(l));
    std::memcpy(hi + r0, &u, sizeof(u));
  }
}

}  // namespace

void FillConvexPolygon(const Point2* hull, int n, std::vector<float>& crossings,
                       image::RowSpans* out) {
  if (n < 3) return;
  float ymin = hull[0].y, ymax = hull[0].y, area = 0;
  for (int i = 0; i < n; ++i) {
    const Point2 a = hull[i], b = hull[i + 1 == n ? 0 : i + 1];
    ymin = std::min(ymin, a.y);
    ymax = std::max(ymax, a.y);
    area += a.x * b.y - b.x * a.y;
  }
  // Rows whose centre line lies inside [ymin, ymax], clipped to the image.
  const int y0 = std::max(0, FastCeil(ymin));
  const int y1 = std::min(out->height() - 1, FastFloor(ymax));
  if (y0 > y1 || area == 0) return;
  const int rows = y1 - y0 + 1;
  const int padded = (rows + kRowBlock - 1) / kRowBlock * kRowBlock;  // whole blocks
  const size_t needed = 2 * static_cast<size_t>(padded) + 4 * static_cast<size_t>(n);
  if (crossings.size() < needed) crossings.resize(needed);
  ConvexRowBounds(hull, n, area > 0 ? 1.0f : -1.0f, y0, rows, crossings.data(),
                  crossings.data() + padded, crossings.data() + 2 * padded);
  out->AddRowBounds(y0, rows, crossings.data(), crossings.data() + padded);
}

void FillConvexPolygon(const std::vector<Eigen::Vector2f>& hull, RenderScratch& scratch,
                       image::RowSpans* out) {
  scratch.poly.clear();
  for (const auto& p : hull) scratch.poly.push_back({p.x(), p.y()});
  FillConvexPolygon(scratch.poly.data(), static_cast<int>(scratch.poly.size()), scratch.crossings,
                    out);
}

SilhouetteRenderer::SilhouetteRenderer(const body::SurfaceTemplate& layout) { BuildRuns(layout); }

SilhouetteRenderer::SilhouetteRenderer(const body::SurfaceMesh& mesh, float tolerance_px) {
  if (!std::isfinite(tolerance_px) || tolerance_px < 0)
    throw InputError(
        "renderer", "detail_tolerance_px",
        "expected a non-negative number of pixels, got " + std::to_string(tolerance_px));
  UMBRA_CHECK(mesh.layout != nullptr, "a surface mesh without its template");
  BuildRuns(*mesh.layout);
  tolerance_px_ = tolerance_px;
  // Levels an octave apart: a part is drawn at most twice as finely as its depth requires.
  if (tolerance_px > 0)
    for (float mm = 1.0f; mm <= 128.0f; mm *= 2.0f) AddLevel(mesh, mm);
}

SilhouetteRenderer::SilhouetteRenderer(const body::SurfaceMesh& mesh, float tolerance_px,
                                       int min_ring_vertices)
    : SilhouetteRenderer(mesh, tolerance_px) {
  if (min_ring_vertices < 0 || min_ring_vertices == 1 || min_ring_vertices == 2)
    throw InputError("renderer", "min_ring_vertices",
                     "expected 0 (all) or at least 3 vertices per ring, got " +
                         std::to_string(min_ring_vertices));
  if (min_ring_vertices == 0) return;
  run_step_.assign(runs_.size(), 1);
  for (size_t r = 0; r < runs_.size(); ++r) {
    const int n = runs_[r].num_vertices;
    for (int step = n / min_ring_vertices; step > 1; --step)
      if (n % step == 0) {
        run_step_[r] = step;
        break;
      }
  }
}

void SilhouetteRenderer::BuildRuns(const body::SurfaceTemplate& layout) {
  const auto& vertex_slice = layout.vertex_slice();
  Level full{0.0f, {}, {}};
  for (int part = 0; part < body::kNumParts; ++part) {
    const int first = layout.part_first_vertex(part);
    const int count = layout.part_num_vertices(part);
    part_runs_[part].first = static_cast<int>(runs_.size());
    full.part_pieces[part].first = static_cast<int>(full.pieces.size());
    if (count > 0) {
      // The part's vertices: bottom cap, the rings in slice order (a slice's ring vertices are
      // contiguous), top cap (surface.h).
      const int bottom_cap = first, top_cap = first + count - 1;
      runs_.push_back({bottom_cap, 1});
      for (int v = bottom_cap + 1; v < top_cap;) {
        int end = v;
        while (end < top_cap && vertex_slice[end] == vertex_slice[v]) ++end;
        UMBRA_CHECK(end - v >= 3 && end - v < kMaxRing,
                    "a surface ring has too few or many vertices");
        runs_.push_back({v, end - v});
        v = end;
      }
      runs_.push_back({top_cap, 1});
      // One piece per neighbouring pair of rings, as the mesh's bands connect them; the end
      // pieces take in the caps too (a cap adds only a sliver, not worth a piece of its own).
      const int first_ring = part_runs_[part].first + 1;
      const int last_ring = static_cast<int>(runs_.size()) - 2;
      for (int r = first_ring; r < last_ring; ++r)
        full.pieces.push_back(
            {part, r, r + 1, r == first_ring ? r - 1 : -1, r + 1 == last_ring ? r + 2 : -1});
    }
    part_runs_[part].second = static_cast<int>(runs_.size());
    full.part_pieces[part].second = static_cast<int>(full.pieces.size());
  }
  levels_ = {std::move(full)};
}

void SilhouetteRenderer::AddLevel(const body::SurfaceMesh& mesh, float tolerance_mm) {
  const auto& v = mesh.local_vertices;
  auto centre = [&](const Run& run) {
    Eigen::Vector3f c = Eigen::Vector3f::Zero();
    for (int k = 0; k < run.num_vertices; ++k) c += v[run.first_vertex + k];
    return Eigen::Vector3f(c / static_cast<float>(run.num_vertices));
  };
  // Whether the rings strictly between a and b lie within the tolerance of the band from a to b:
  // each vertex against the straight interpolation of its counterparts on a and b, at the
  // ring's position along the band (the hull of a and b holds that interpolation).
  auto band_fits = [&](int a, int b) {
    const Run &ra = runs_[a], &rb = runs_[b];
    if (ra.num_vertices != rb.num_vertices) return false;
    const Eigen::Vector3f ca = centre(ra), axis = centre(rb) - ca;
    const float length2 = axis.squaredNorm();
    if (length2 <= 0) return false;
    for (int k = a + 1; k < b; ++k) {
      const Run& rk = runs_[k];
      if (rk.num_vertices != ra.num_vertices) return false;
      const float t = (centre(rk) - ca).dot(axis) / length2;
      for (int j = 0; j < rk.num_vertices; ++j) {
        const Eigen::Vector3f band = (1 - t) * v[ra.first_vertex + j] + t * v[rb.first_vertex + j];
        if ((v[rk.first_vertex + j] - band).norm() > tolerance_mm) return false;
      }
    }
    return true;
  };
  // How far a cap vertex sticks out beyond its end ring, along the part's axis there.
  auto cap_protrusion = [&](int cap, int end_ring, int inner_ring) {
    const Eigen::Vector3f e = centre(runs_[end_ring]);
    const Eigen::Vector3f axis = (e - centre(runs_[inner_ring])).normalized();
    return (v[runs_[cap].first_vertex] - e).dot(axis);
  };
  Level level{tolerance_mm, {}, {}};
  for (int part = 0; part < body::kNumParts; ++part) {
    level.part_pieces[part].first = static_cast<int>(level.pieces.size());
    const auto [first_run, end_run] = part_runs_[part];
    if (first_run < end_run) {
      const int first_ring = first_run + 1, last_ring = end_run - 2;
      const bool cap_a = cap_protrusion(first_run, first_ring, first_ring + 1) > tolerance_mm;
      const bool cap_b = cap_protrusion(end_run - 1, last_ring, last_ring - 1) > tolerance_mm;
      // Greedy: each piece reaches as far as the band still fits.
      for (int a = first_ring; a < last_ring;) {
        int b = a + 1;
        while (b < last_ring && band_fits(a, b + 1)) ++b;
        level.pieces.push_back({part, a, b, a == first_ring && cap_a ? first_run : -1,
                                b == last_ring && cap_b ? end_run - 1 : -1});
        a = b;
      }
    }
    level.part_pieces[part].second = static_cast<int>(level.pieces.size());
  }
  levels_.push_back(std::move(level));
}

namespace {

// A projected run in counter-clockwise order (positive signed area): a convex polygon, or a
// single point (a cap vertex).
struct ProjectedRun {
  const Point2* p;
  int n;
  bool ccw;
  Point2 At(int k) const { return p[k]; }
  int Next(int k) const {
    if (ccw) return k + 1 == n ? 0 : k + 1;
    return k == 0 ? n - 1 : k - 1;
  }
  int Prev(int k) const {
    if (ccw) return k == 0 ? n - 1 : k - 1;
    return k + 1 == n ? 0 : k + 1;
  }
  // The vertices furthest along (nx, ny) and against it, and the range of the projections on
  // the perpendicular (-ny, nx).
  void Extremes(float nx, float ny, int& along, int& against, float& lo_perp,
                float& hi_perp) const {
    along = against = 0;
    float hi = nx * p[0].x + ny * p[0].y, lo = hi;
    lo_perp = hi_perp = nx * p[0].y - ny * p[0].x;
    for (int k = 1; k < n; ++k) {
      const float dot = nx * p[k].x + ny * p[k].y;
      const float perp = nx * p[k].y - ny * p[k].x;
      // Selects rather than branches: which vertex is furthest is data, not predictable.
      along = dot > hi ? k : along;
      hi = std::max(hi, dot);
      against = dot < lo ? k : against;
      lo = std::min(lo, dot);
      lo_perp = std::min(lo_perp, perp);
      hi_perp = std::max(hi_perp, perp);
    }
  }
};

// Moves p on P and q on Q until P and Q both lie left of the line p -> q (a common outer
// tangent, an edge of their hull). For convex P and Q it suffices to check each end's two
// neighbours. Returns false when no such line was found (one inside the other, or a ring so
// nearly edge-on that rounding made it non-convex).
bool Bridge(const ProjectedRun& P, const ProjectedRun& Q, int& p, int& q) {
  const int max_steps = 2 * (P.n + Q.n) + 4;
  for (int step = 0; step < max_steps; ++step) {
    const Point2 a = P.At(p), b = Q.At(q);
    const float ex = b.x - a.x, ey = b.y - a.y;
    auto outside = [&](const Point2& r) { return ex * (r.y - a.y) - ey * (r.x - a.x) < 0; };
    // Moves `at` to a neighbour on R that lies outside the line, if there is one.
    auto step_out = [&](const ProjectedRun& R, int& at) {
      if (R.n < 2) return false;
      const int next = R.Next(at), prev = R.Prev(at);
      if (outside(R.At(next))) {
        at = next;
        return true;
      }
      if (outside(R.At(prev))) {
        at = prev;
        return true;
      }
      return false;
    };
    if (step_out(P, p) || step_out(Q, q)) continue;
    return true;
  }
  return false;
}

// Whether Q's vertices strictly between q_out and q_in (counter-clockwise; the arc that the
// bridges leave out) lie left of every edge of P's arc from p_in to p_out. Two convex polygons
// that cross have four bridges, not two; then some left-out vertex pokes out of the other's arc.
// As the edges of P's arc turn counter-clockwise, the vertex of Q furthest outside each moves
// counter-clockwise too, so one pass over both arcs suffices.
bool ArcCovers(const ProjectedRun& P, int p_in, int p_out, const ProjectedRun& Q, int q_out,
               int q_in) {
  if (P.n < 2 || Q.n < 2) return true;  // a point's hull with anything has two bridges
  int j = q_out;
  for (int i = p_in; i != p_out; i = P.Next(i)) {
    const Point2 a = P.At(i), b = P.At(P.Next(i));
    const float ex = b.x - a.x, ey = b.y - a.y;
    auto side = [&](const Point2& r) { return ex * (r.y - a.y) - ey * (r.x - a.x); };
    float worst = side(Q.At(j));
    for (int k = Q.Next(j); k != q_in; k = Q.Next(k)) {
      const float s = side(Q.At(k));
      if (s >= worst) break;
      worst = s;
      j = k;
    }
    // Outside by more than 1e-3 px (rounding of vertices that touch the edge is far less).
    if (worst < -1e-3f * (std::abs(ex) + std::abs(ey))) return false;
  }
  return true;
}

// Whether every vertex of Q lies inside the convex polygon P (or on its boundary).
bool Contains(const ProjectedRun& P, const ProjectedRun& Q) {
  if (P.n < 3) return false;
  for (int k = 0; k < P.n; ++k) {
    const Point2 a = P.At(k), b = P.At(P.Next(k));
    const float ex = b.x - a.x, ey = b.y - a.y;
    for (int j = 0; j < Q.n; ++j)
      if (ex * (Q.p[j].y - a.y) - ey * (Q.p[j].x - a.x) < 0) return false;
  }
  return true;
}

// Copies P's vertices counter-clockwise into `out`.
void CopyCounterClockwise(const ProjectedRun& P, std::vector<Point2>& out) {
  out.resize(P.n);
  for (int k = 0, i = 0; k < P.n; ++k, i = P.Next(i)) out[k] = P.At(i);
}

// ConvexPairHull by bridges; false when there are none and neither run contains the other.
bool BridgedHull(const ProjectedRunInfo& ia, const ProjectedRunInfo& ib, std::vector<Point2>& h) {
  // The hull of two convex polygons A and B is A's arc between the two bridges (common outer
  // tangents), a bridge, B's arc and the other bridge. Each bridge starts from the vertices
  // furthest to one side of the line joining the centres, usually one or two steps away.
  const ProjectedRun A{ia.p, ia.n, ia.ccw}, B{ib.p, ib.n, ib.ccw};
  const float dx = ib.cx - ia.cx, dy = ib.cy - ia.cy;
  if (dx * dx + dy * dy < 1e-8f) return false;  // concentric: the general hull decides
  // Going counter-clockwise round the hull from A to B, the interior is on the left, so the
  // bridge A -> B lies on the right of the direction A -> B, along (dy, -dx).
  int a_out, a_in, b_in, b_out;
  float a_lo, a_hi, b_lo, b_hi;  // projections on the direction A -> B
  A.Extremes(dy, -dx, a_out, a_in, a_lo, a_hi);
  B.Extremes(dy, -dx, b_in, b_out, b_lo, b_hi);
  if (!Bridge(A, B, a_out, b_in) || !Bridge(B, A, b_out, a_in)) {
    // No bridges: one run inside the other (a cap seen along its part's axis, say).
    if (Contains(A, B)) {
      CopyCounterClockwise(A, h);
      return true;
    }
    if (Contains(B, A)) {
      CopyCounterClockwise(B, h);
      return true;
    }
    return false;
  }
  // Runs separated by a line (as neighbouring slices of a limb seen from the side) have exactly
  // two bridges; others may cross and have four.
  const bool separated = a_hi <= b_lo;
  if (!separated &&
      (!ArcCovers(A, a_in, a_out, B, b_out, b_in) || !ArcCovers(B, b_in, b_out, A, a_out, a_in)))
    return false;  // the runs cross
  h.resize(A.n + B.n + 2);
  int k = 0;
  for (int i = a_in;; i = A.Next(i)) {
    h[k++] = A.At(i);
    if (i == a_out || k > A.n) break;
  }
  const int a_count = k;
  for (int i = b_in;; i = B.Next(i)) {
    h[k++] = B.At(i);
    if (i == b_out || k - a_count > B.n) break;
  }
  h.resize(k);
  return true;
}

// The hull of a convex polygon R and a point q (a cap vertex and its end ring: half of all the
// hulls drawn), counter-clockwise, by one pass of cross products instead of walking for bridges:
// q lies outside a contiguous run of R's edges (those it sees), and the hull is R's vertices
// from the end of that run round to its start, then q. False when the run is not contiguous or
// takes in every edge (rounding in a ring seen edge-on); BridgedHull decides then.
// A projected ring: its orientation (signed area), centre and whether every vertex is in front
// of the camera; lowers `nearest` to its nearest vertex's depth.
ProjectedRunInfo DescribeRun(const Point2* p, const float* depth, int m, float& nearest) {
  float area = 0, sx = 0, sy = 0;
  bool visible = true;
  for (int k = 0; k < m; ++k) {
    const int q = k + 1 < m ? k + 1 : 0;
    area += p[k].x * p[q].y - p[q].x * p[k].y;
    sx += p[k].x;
    sy += p[k].y;
    visible &= depth[k] > kNearMm;
    nearest = std::min(nearest, depth[k]);
  }
  const float inv = 1.0f / static_cast<float>(m);
  return {p, m, area >= 0, visible, sx * inv, sy * inv};
}

bool PointHull(const ProjectedRunInfo& r, Point2 q, std::vector<Point2>& h) {
  const int n = r.n;
  std::array<bool, kMaxRing> sees;
  int num_seen = 0;
  for (int i = 0; i < n; ++i) {
    const Point2 a = r.p[i], b = r.p[i + 1 == n ? 0 : i + 1];
    const float cross = (b.x - a.x) * (q.y - a.y) - (b.y - a.y) * (q.x - a.x);
    sees[i] = r.ccw ? cross < 0 : cross > 0;
    num_seen += sees[i];
  }
  if (num_seen == 0) {  // q inside (or on) R
    CopyCounterClockwise({r.p, r.n, r.ccw}, h);
    return true;
  }
  if (num_seen == n) return false;
  // The run of seen edges, in the ring's own order: from edge `first` to edge `last`.
  int first = -1, last = -1, starts = 0;
  for (int i = 0; i < n; ++i) {
    if (!sees[i]) continue;
    if (!sees[i == 0 ? n - 1 : i - 1]) first = i, ++starts;
    if (!sees[i + 1 == n ? 0 : i + 1]) last = i;
  }
  if (starts != 1) return false;
  h.clear();
  for (int i = last + 1 == n ? 0 : last + 1;; i = i + 1 == n ? 0 : i + 1) {
    h.push_back(r.p[i]);
    if (i == first) break;
  }
  h.push_back(q);
  if (!r.ccw) std::reverse(h.begin(), h.end());
  return true;
}

}  // namespace

void ConvexPairHull(const ProjectedRunInfo& a, const ProjectedRunInfo& b, std::vector<Point2>& h,
                    RenderScratch& scratch) {
  // A cap vertex and its ring (rings have at most kMaxRing vertices, PointHull's limit).
  if (a.n == 1 && b.n >= 3 && b.n <= kMaxRing && PointHull(b, a.p[0], h)) return;
  if (b.n == 1 && a.n >= 3 && a.n <= kMaxRing && PointHull(a, b.p[0], h)) return;
  if (BridgedHull(a, b, h)) return;
  scratch.points.clear();
  for (const ProjectedRunInfo* r : {&a, &b})
    for (int k = 0; k < r->n; ++k) scratch.points.emplace_back(r->p[k].x, r->p[k].y);
  ConvexHull(scratch.points, &scratch.hull);  // counter-clockwise
  h.clear();
  for (const auto& q : scratch.hull) h.push_back({q.x(), q.y()});
}

void SilhouetteRenderer::RenderPart(const camera::Camera& camera,
                                    const std::vector<Eigen::Vector3f>& world_vertices, int part,
                                    RenderScratch& scratch, image::RowSpans* out) const {
  const auto [first_run, end_run] = part_runs_[part];
  if (first_run == end_run) return;
  if (!run_step_.empty()) {  // a decimated renderer
    const float nearest = ProjectDecimated(camera, world_vertices, part, scratch);
    DrawPieces(
        levels_[levels_.size() == 1
                    ? 0
                    : LevelAt(nearest / static_cast<float>(std::max(camera.fx(), camera.fy())))],
        part, scratch, out);
    return;
  }
  const int v0 = runs_[first_run].first_vertex;
  const int v1 = runs_[end_run - 1].first_vertex + runs_[end_run - 1].num_vertices;
  const size_t n = world_vertices.size();
  if (scratch.uv.size() < n) {
    scratch.uv.resize(n);
    scratch.depth.resize(n);
  }
  // Vector3f is three packed floats, so the vertices are already the xyz array ProjectMany takes.
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float));
  static_assert(sizeof(Point2) == 2 * sizeof(float));
  camera.ProjectMany(world_vertices[v0].data(), v1 - v0,
                     reinterpret_cast<float*>(scratch.uv.data() + v0), scratch.depth.data() + v0);
  // Per run: orientation, centre and whether it is in front of the camera.
  float nearest = std::numeric_limits<float>::max();
  if (scratch.runs.size() < static_cast<size_t>(end_run - first_run))
    scratch.runs.resize(end_run - first_run);
  for (int r = first_run; r < end_run; ++r) {
    const Run& run = runs_[r];
    ProjectedRunInfo& info = scratch.runs[r - first_run];
    info = DescribeRun(scratch.uv.data() + run.first_vertex,
                       scratch.depth.data() + run.first_vertex, run.num_vertices, nearest);
  }
  // The level of detail of the part's nearest vertex (a pixel there is nearest / f mm wide).
  const Level& level =
      levels_[levels_.size() == 1
                  ? 0
                  : LevelAt(nearest / static_cast<float>(std::max(camera.fx(), camera.fy())))];
  DrawPieces(level, part, scratch, out);
}

void SilhouetteRenderer::DrawPieces(const Level& level, int part, RenderScratch& scratch,
                                    image::RowSpans* out) const {
  const int first_run = part_runs_[part].first;
  for (int i = level.part_pieces[part].first; i < level.part_pieces[part].second; ++i) {
    const Piece& piece = level.pieces[i];
    ProjectedRunInfo a = scratch.runs[piece.run_a - first_run];
    ProjectedRunInfo b = scratch.runs[piece.run_b - first_run];
    // A cap joins its ring first; the hull of the two is convex, counter-clockwise.
    auto with_cap = [&](int cap, ProjectedRunInfo& ring, std::vector<Point2>& poly) {
      if (cap < 0) return;
      const ProjectedRunInfo& c = scratch.runs[cap - first_run];
      ConvexPairHull(c, ring, poly, scratch);
      ring = {poly.data(), static_cast<int>(poly.size()), true, ring.visible && c.visible, ring.cx,
              ring.cy};
    };
    with_cap(piece.cap_a, a, scratch.capped[0]);
    with_cap(piece.cap_b, b, scratch.capped[1]);
    if (!a.visible || !b.visible) continue;
    ConvexPairHull(a, b, scratch.poly, scratch);
    FillConvexPolygon(scratch.poly.data(), static_cast<int>(scratch.poly.size()), scratch.crossings,
                      out);
  }
}

float SilhouetteRenderer::ProjectDecimated(const camera::Camera& camera,
                                           const std::vector<Eigen::Vector3f>& world_vertices,
                                           int part, RenderScratch& scratch) const {
  const auto [first_run, end_run] = part_runs_[part];
  scratch.kept.clear();
  for (int r = first_run; r < end_run; ++r)
    for (int k = 0; k < runs_[r].num_vertices; k += run_step_[r])
      scratch.kept.push_back(world_vertices[runs_[r].first_vertex + k]);
  const size_t n = scratch.kept.size();
  if (scratch.uv.size() < n) {
    scratch.uv.resize(n);
    scratch.depth.resize(n);
  }
  camera.ProjectMany(scratch.kept[0].data(), static_cast<int>(n),
                     reinterpret_cast<float*>(scratch.uv.data()), scratch.depth.data());
  float nearest = std::numeric_limits<float>::max();
  if (scratch.runs.size() < static_cast<size_t>(end_run - first_run))
    scratch.runs.resize(end_run - first_run);
  int offset = 0;
  for (int r = first_run; r < end_run; ++r) {
    const Point2* p = scratch.uv.data() + offset;
    const float* depth = scratch.depth.data() + offset;
    const int m = (runs_[r].num_vertices + run_step_[r] - 1) / run_step_[r];
    offset += m;
    scratch.runs[r - first_run] = DescribeRun(p, depth, m, nearest);
  }
  return nearest;
}

void SilhouetteRenderer::Render(const camera::Camera& camera,
                                const std::vector<Eigen::Vector3f>& world_vertices,
                                const body::PartMask& parts, RenderScratch& scratch,
                                image::RowSpans* out, bool normalize) const {
  out->Reset(camera.width(), camera.height());
  for (int part = 0; part < body::kNumParts; ++part)
    if (parts.test(part)) RenderPart(camera, world_vertices, part, scratch, out);
  if (normalize) out->Normalize();
}

void SilhouetteRenderer::RenderCached(const camera::Camera& camera, body::PoseState& state,
                                      const body::PartMask& parts, PartSpanCache& cache,
                                      RenderScratch& scratch, image::RowSpans* out,
                                      bool normalize) const {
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
  if (normalize) out->Normalize();
}

}  // namespace umbra::render
