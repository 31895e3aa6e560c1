// Silhouettes of the body model per camera (thesis 4.3, 4.4.2), as merged per-row spans.
//
// The surface is drawn as convex pieces: the projected hull of two neighbouring slices of a
// part (caps included), scan-converted straight into row spans instead of rasterising ~2000
// small triangles (DESIGN.md, "the hot path"). Within a part, neighbouring slices are close
// enough that their hull follows the surface to within a pixel or two at tracking resolutions.
// Partial models draw only the parts in a PartMask.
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
struct RenderScratch {
  std::vector<float> xyz;                     // world vertices of the drawn parts, packed
  std::vector<float> uv;                      // their projections
  std::vector<float> depth;                   // their camera depths
  std::vector<Point2> poly;                   // the hull of the current piece
  std::vector<Eigen::Vector2f> points, hull;  // fallback hull (a ring seen edge-on)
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
  explicit SilhouetteRenderer(const body::SurfaceTemplate& layout = body::SurfaceTemplate::Get());

  // Renders the parts in `parts` of the posed surface `world_vertices` (PoseState::WorldVertices)
  // into `out`, which is reset to the camera's image size and normalized on return. Pieces
  // with a vertex closer than 10 mm to the camera plane are skipped (no body is that close).
  void Render(const camera::Camera& camera, const std::vector<Eigen::Vector3f>& world_vertices,
              const body::PartMask& parts, RenderScratch& scratch, image::RowSpans* out) const;

  // As Render, re-using `cache` for the parts whose frames did not change since the last call
  // with the same `state` (the caching of 3.3.3 carried on to projections and spans).
  void RenderCached(const camera::Camera& camera, body::PoseState& state,
                    const body::PartMask& parts, PartSpanCache& cache, RenderScratch& scratch,
                    image::RowSpans* out) const;

  // Number of convex pieces of the whole model.
  int num_pieces() const { return static_cast<int>(pieces_.size()); }

 private:
  // A run of a piece's vertices: a ring (a planar convex polygon in cyclic order, whose
  // projection is convex too) or a single cap vertex.
  struct Run {
    int first_vertex;
    int num_vertices;
  };
  struct Piece {
    int part;
    int first_vertex;  // contiguous vertices of two neighbouring slices
    int num_vertices;
    int first_run;
    int num_runs;
  };
  // The hull of a piece: rings give two x-monotone chains each, merged in linear time, then
  // the monotone chain; falls back to sorting if a projected ring is not convex (seen edge-on).
  void PieceHull(const Piece& piece, RenderScratch& scratch) const;
  // Projects and rasterises one part into `out` (not normalized).
  void RenderPart(const camera::Camera& camera, const std::vector<Eigen::Vector3f>& vertices,
                  int part, RenderScratch& scratch, image::RowSpans* out) const;
  std::vector<Run> runs_;
  std::vector<Piece> pieces_;
  std::array<std::pair<int, int>, body::kNumParts> part_pieces_{};  // [first, end) into pieces_
};

// Fills the convex polygon `hull` (counter-clockwise or clockwise) into `out`: the pixels whose
// centres (integer coordinates, OpenCV's convention) lie inside. Exposed for tests.
void FillConvexPolygon(const std::vector<Eigen::Vector2f>& hull, RenderScratch& scratch,
                       image::RowSpans* out);
void FillConvexPolygon(const std::vector<Point2>& hull, image::RowSpans* out);

// Andrew's monotone chain; returns the hull counter-clockwise without repeated points.
void ConvexHull(std::vector<Eigen::Vector2f>& points, std::vector<Eigen::Vector2f>* hull);

}  // namespace umbra::render
