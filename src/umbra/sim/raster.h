// A small z-buffered triangle rasteriser for the capture studio (thesis 4.6.1: model projections
// seen from virtual cameras). Every pixel carries a depth, a label (what is seen there) and a
// colour, so occlusions between the subject, objects and furniture come out right.
//
// Pixel convention (camera.h): integer coordinates are pixel centres; a pixel is covered when its
// centre lies inside the projected triangle (edges inclusive). Depth is the camera-frame z in mm
// and is interpolated perspective-correctly (1/z is linear in the image), as are the attributes.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/core.hpp>
#include <vector>

#include "umbra/camera/camera.h"

namespace umbra::sim {

// What a pixel shows. Stored in label images (groundtruth) as these values.
enum Label : std::uint8_t {
  kLabelNone = 0,      // nothing rendered (clean mode background)
  kLabelSubject = 1,   // the tracked person
  kLabelPerson = 2,    // the second person walking through
  kLabelOccluder = 3,  // the static occluder (table, chair)
  kLabelDynamic = 4,   // the dynamic object (door, carried box)
  kLabelFloor = 5,
  kLabelWall = 6,
  kLabelCeiling = 7,
  kLabelFurniture = 8,
};

// Nearest distance in front of a camera that is drawn, mm; triangles crossing it are clipped.
inline constexpr float kNearPlaneMm = 50.0f;

// Depth, label and colour per pixel (row-major, width * height). Colour is BGR in [0, 255]
// as floats so shading, shadows and gain add up without rounding.
struct Canvas {
  int width = 0;
  int height = 0;
  std::vector<float> depth;
  std::vector<std::uint8_t> label;
  std::vector<cv::Vec3f> colour;

  Canvas() = default;
  Canvas(int w, int h) { Reset(w, h); }
  // Sizes the buffers and clears them: depth +inf, label kLabelNone, colour black.
  void Reset(int w, int h);
  // The label buffer as a CV_8U image (a copy).
  cv::Mat LabelImage() const;
  // 0/255 mask of the pixels whose label is in `labels`.
  cv::Mat Mask(std::initializer_list<Label> labels) const;
};

// A projected vertex: pixel (x, y) and camera depth z (mm, > 0).
struct ScreenPoint {
  float x, y, z;
};

// Calls fragment(x, y, z, b0, b1, b2) for every pixel centre (x, y) inside the triangle abc that
// lies in [0, width) x [0, height); z is the perspective-correct depth and b the
// perspective-correct barycentric weights of a, b, c. Degenerate triangles draw nothing.
template <class Fragment>
void RasterizeTriangle(const ScreenPoint& a, const ScreenPoint& b, const ScreenPoint& c, int width,
                       int height, Fragment&& fragment) {
  const float area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  if (!(std::abs(area) > 1e-9f)) return;
  const int x0 = std::max(0, static_cast<int>(std::ceil(std::min({a.x, b.x, c.x}))));
  const int x1 = std::min(width - 1, static_cast<int>(std::floor(std::max({a.x, b.x, c.x}))));
  const int y0 = std::max(0, static_cast<int>(std::ceil(std::min({a.y, b.y, c.y}))));
  const int y1 = std::min(height - 1, static_cast<int>(std::floor(std::max({a.y, b.y, c.y}))));
  if (x0 > x1 || y0 > y1) return;
  const float inv_area = 1.0f / area;
  const float iza = 1.0f / a.z, izb = 1.0f / b.z, izc = 1.0f / c.z;
  // Edge functions w_a (opposite a), w_b, w_c as affine functions of (x, y), normalised by the
  // signed area so that inside means all >= 0 for either winding.
  const float wa_dx = (b.y - c.y) * inv_area, wa_dy = (c.x - b.x) * inv_area;
  const float wb_dx = (c.y - a.y) * inv_area, wb_dy = (a.x - c.x) * inv_area;
  const float wa0 = ((b.x - x0) * (c.y - y0) - (b.y - y0) * (c.x - x0)) * inv_area;
  const float wb0 = ((c.x - x0) * (a.y - y0) - (c.y - y0) * (a.x - x0)) * inv_area;
  constexpr float kEps = -1e-6f;
  for (int y = y0; y <= y1; ++y) {
    const float dy = static_cast<float>(y - y0);
    float wa = wa0 + dy * wa_dy;
    float wb = wb0 + dy * wb_dy;
    for (int x = x0; x <= x1; ++x, wa += wa_dx, wb += wb_dx) {
      const float wc = 1.0f - wa - wb;
      if (wa < kEps || wb < kEps || wc < kEps) continue;
      const float la = wa * iza, lb = wb * izb, lc = wc * izc;
      const float iz = la + lb + lc;
      const float z = 1.0f / iz;
      fragment(x, y, z, la * z, lb * z, lc * z);
    }
  }
}

// A triangle mesh in world coordinates (mm) with per-vertex colours (already shaded, BGR
// 0..255) and one label per triangle.
struct Mesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;
  std::vector<cv::Vec3f> colours;    // per vertex; empty: black
  std::vector<std::uint8_t> labels;  // per triangle; empty: `default_label`
  std::uint8_t default_label = kLabelNone;

  void Append(const Mesh& other);
};

// Draws `mesh` into `canvas` with depth test, as seen by `camera`. Triangles wholly behind the
// near plane are skipped, those crossing it are clipped; distortion is applied per vertex (edges
// stay straight, fine for the small triangles used here). The canvas must have the camera's size.
void DrawMesh(const camera::Camera& camera, const Mesh& mesh, Canvas& canvas);

// Sets `mask` (CV_8U, camera size) to 255 wherever a triangle of `vertices`/`triangles` covers a
// pixel centre (no depth test: the silhouette). Triangles with a vertex behind the near plane are
// skipped.
void DrawSilhouette(const camera::Camera& camera, const std::vector<Eigen::Vector3f>& vertices,
                    const std::vector<Eigen::Vector3i>& triangles, cv::Mat& mask);

// Projects world points with the camera (float, ProjectMany). `uv` gets 2n floats, `depth` n.
void ProjectPoints(const camera::Camera& camera, const std::vector<Eigen::Vector3f>& points,
                   std::vector<float>& uv, std::vector<float>& depth);

}  // namespace umbra::sim
