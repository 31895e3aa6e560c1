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
#include "umbra/render/triangle_raster.h"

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
  // People 2, 3, ... of a capture of several subjects (StudioOptions::people): 9, 10, ...
  kLabelPeople = 9,
};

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

// The rasteriser itself is render::RasterizeTriangle (render/triangle_raster.h): the
// triangle-index rendering of the observation model (thesis 5.1.2) draws with it too.
using render::kNearPlaneMm;
using render::RasterizeTriangle;
using render::ScreenPoint;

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
