// Silhouettes of the body model per camera (thesis 4.3, 4.4.2), as merged per-row spans.
//
// The surface is drawn as convex pieces: the projected hull of two neighbouring slices of a
// part (caps included), scan-converted straight into row spans instead of rasterising ~2000
// small triangles (docs/design.md, "The hot path"). Within a part, neighbouring slices are close
// enough that their hull follows the surface to within a pixel or two at tracking resolutions.
// Partial models draw only the parts in a PartMask.
//
// Level of detail: a renderer built for a subject's mesh with a pixel tolerance lets a piece
// span several slices when the slices between lie within that tolerance of the straight band
// joining its end rings, judged per part and camera at the part's depth (a head 4 m from a
// 384x288 camera is about 20 pixels tall; its seven slices are not all visible there). Caps
// that stick out less than the tolerance are left off too. At tolerance 0 every slice is drawn.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "umbra/body/kinematics.h"
#include "umbra/body/surface.h"
#include "umbra/camera/camera.h"
#include "umbra/image/row_spans.h"

namespace umbra::render {

struct Point2 {
  float x, y;
};

// Per-thread buffers of SilhouetteRenderer; reused across calls, so steady-state rendering
// allocates nothing.
// A projected ring (or cap vertex) of the part being drawn.
struct ProjectedRunInfo {
  const Point2* p;  // its vertices, in the ring's order
  int n;
  bool ccw;      // positive signed area in image coordinates
  bool visible;  // every vertex in front of the camera
  float cx, cy;  // centre
};

struct RenderScratch {
  std::vector<Point2> uv;                     // projections of the drawn vertices
  std::vector<float> depth;                   // their camera depths
  std::vector<ProjectedRunInfo> runs;         // the runs of the part being drawn
  std::vector<Point2> poly;                   // the hull of the current piece
  std::array<std::vector<Point2>, 2> capped;  // its end rings' hulls with their caps
  std::vector<float> crossings;               // its edges and their crossings per row
  std::vector<Eigen::Vector2f> points, hull;  // general hull (one run inside the other)
  std::vector<Eigen::Vector3f> kept;          // a decimated renderer's kept vertices
};

// The spans of every part of the last pose rendered into one camera, keyed by the PoseState's
// part versions (3.3.3): a part whose frame did not change is not projected or rasterised
// again. One per camera and thread.
struct PartSpanCache {
  const void* state = nullptr;  // the PoseState the versions refer to
  std::array<std::uint64_t, body::kNumParts> version{};
  std::array<image::RowSpans, body::kNumParts> spans;
};

class SilhouetteRenderer {
 public:
  // Draws every slice of the template's parts.
  explicit SilhouetteRenderer(const body::SurfaceTemplate& layout = body::SurfaceTemplate::Get());
  // Draws `mesh` (a subject's surface) with the level of detail of `tolerance_px` (see the file
  // comment; 0 = every slice). Throws InputError when the tolerance is negative or not finite.
  SilhouetteRenderer(const body::SurfaceMesh& mesh, float tolerance_px);
  // The same drawing every ring with only some of its vertices, for coarse levels of detail:
  // every s-th, the largest s that divides the ring's size and leaves at least
  // `min_ring_vertices` (a regular 16-gon becomes an 8-gon at 8: its outline moves inwards by
  // at most 1 - cos(22.5 deg), 8 % of the radius). Only the kept vertices are projected. 0 keeps
  // every vertex (the constructor above). InputError for a negative count, or 1 or 2.
  SilhouetteRenderer(const body::SurfaceMesh& mesh, float tolerance_px, int min_ring_vertices);

  // Renders the parts in `parts` of the posed surface `world_vertices` (PoseState::WorldVertices)
  // into `out`, which is reset to the camera's image size and normalized on return (unless
  // `normalize` is false, see RenderCached). Pieces with a vertex closer than 10 mm to the
  // camera plane are skipped (no body is that close).
  void Render(const camera::Camera& camera, const std::vector<Eigen::Vector3f>& world_vertices,
              const body::PartMask& parts, RenderScratch& scratch, image::RowSpans* out,
              bool normalize = true) const;

  // As Render, re-using `cache` for the parts whose frames did not change since the last call
  // with the same `state` (the caching of 3.3.3 carried on to projections and spans). With
  // `normalize` false, `out` holds the pieces' overlapping spans as drawn (for
  // image::CountShapeOfUnion, which needs no Normalize).
  void RenderCached(const camera::Camera& camera, body::PoseState& state,
                    const body::PartMask& parts, PartSpanCache& cache, RenderScratch& scratch,
                    image::RowSpans* out, bool normalize = true) const;

  // Number of convex pieces of the whole model at full detail, and at the level of detail of a
  // subject `depth_mm` from a camera with focal length `focal_px`.
  int num_pieces() const { return static_cast<int>(levels_[0].pieces.size()); }
  int num_pieces(double depth_mm, double focal_px) const {
    return static_cast<int>(
        levels_[LevelAt(static_cast<float>(depth_mm / focal_px))].pieces.size());
  }

 private:
  // A run of the surface's vertices: a ring (a planar convex polygon in cyclic order, whose
  // projection is convex too) or a single cap vertex.
  struct Run {
    int first_vertex;
    int num_vertices;
  };
  // A convex piece: the hull of two neighbouring rings of a part (a band of the mesh), and of
  // the part's caps (runs cap_a, cap_b; -1 when none) at its ends.
  struct Piece {
    int part;
    int run_a, run_b;
    int cap_a, cap_b;
  };
  // The pieces of one level of detail: each approximates the surface within `tolerance_mm`.
  struct Level {
    float tolerance_mm;
    std::vector<Piece> pieces;
    std::array<std::pair<int, int>, body::kNumParts> part_pieces{};  // [first, end) into pieces
  };
  // Splits the template's vertices into runs; the pieces of level 0 join neighbouring rings.
  void BuildRuns(const body::SurfaceTemplate& layout);
  // Adds the level that approximates `mesh` within `tolerance_mm`.
  void AddLevel(const body::SurfaceMesh& mesh, float tolerance_mm);
  // The coarsest level whose tolerance is at most tolerance_px_ pixels of `mm_per_px`.
  int LevelAt(float mm_per_px) const {
    int level = 0;
    while (level + 1 < static_cast<int>(levels_.size()) &&
           levels_[level + 1].tolerance_mm <= tolerance_px_ * mm_per_px)
      ++level;
    return level;
  }
  // Projects and rasterises one part into `out` (not normalized).
  void RenderPart(const camera::Camera& camera, const std::vector<Eigen::Vector3f>& vertices,
                  int part, RenderScratch& scratch, image::RowSpans* out) const;
  // Projects the kept vertices of a decimated renderer's part (run_step_) into scratch.runs;
  // returns the nearest depth.
  float ProjectDecimated(const camera::Camera& camera, const std::vector<Eigen::Vector3f>& vertices,
                         int part, RenderScratch& scratch) const;
  // Rasterises the pieces of one level of a part from the projected runs in scratch.runs.
  void DrawPieces(const Level& level, int part, RenderScratch& scratch, image::RowSpans* out) const;
  std::vector<Run> runs_;
  std::array<std::pair<int, int>, body::kNumParts> part_runs_{};  // [first, end) into runs_
  std::vector<Level> levels_;  // finest first; levels_[0] draws every ring
  float tolerance_px_ = 0;
  std::vector<int> run_step_;  // per run: every how many vertices are drawn; empty: all
};

// Fills the convex polygon `hull` (counter-clockwise or clockwise) into `out`: the pixels whose
// centres (integer coordinates, OpenCV's convention) lie inside. Exposed for tests.
void FillConvexPolygon(const std::vector<Eigen::Vector2f>& hull, RenderScratch& scratch,
                       image::RowSpans* out);
// The same for Point2 vertices, with the caller's buffer for the edges and their crossings.
void FillConvexPolygon(const Point2* hull, int n, std::vector<float>& crossings,
                       image::RowSpans* out);

// The convex hull of two convex polygons (vertices in cyclic order as `ccw` says; n == 1 is a
// point), counter-clockwise. In time linear in the hull's size: the two bridges (common outer
// tangents) and the arcs between them; Andrew's monotone chain when there are no bridges and
// neither contains the other (rounding in a ring seen edge-on). Exposed for tests.
void ConvexPairHull(const ProjectedRunInfo& a, const ProjectedRunInfo& b, std::vector<Point2>& hull,
                    RenderScratch& scratch);

// Andrew's monotone chain; returns the hull counter-clockwise without repeated points.
void ConvexHull(std::vector<Eigen::Vector2f>& points, std::vector<Eigen::Vector2f>* hull);

}  // namespace umbra::render
