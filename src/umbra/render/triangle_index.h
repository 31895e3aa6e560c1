// The triangle-index rendering of the body surface (thesis 5.1.2): every pixel of a model
// projection gets the global index of the surface triangle seen there, drawn with the z-buffer
// algorithm so that only visible triangles win. The colour appearance model learns a colour per
// triangle from it (which image colour belongs to which triangle) and renders the model's
// colours through it (Eq. 5.1).
//
// The image keeps the rectangle it touched, so clearing and reading cost the drawn area, not
// the image: a head is a few hundred pixels of a 640x480 image.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "umbra/body/kinematics.h"
#include "umbra/body/surface.h"
#include "umbra/camera/camera.h"

namespace umbra::render {

inline constexpr std::int32_t kNoTriangle = -1;

class TriangleIndexImage {
 public:
  TriangleIndexImage() = default;
  TriangleIndexImage(int width, int height) { Resize(width, height); }
  // Sizes the buffers (all clear).
  void Resize(int width, int height);
  // Clears the touched rectangle.
  void Clear();

  int width() const { return width_; }
  int height() const { return height_; }
  // The rectangle holding every drawn pixel (empty when none is).
  cv::Rect bounds() const { return bounds_; }
  std::int32_t at(int x, int y) const { return index_[static_cast<size_t>(y) * width_ + x]; }
  float depth(int x, int y) const { return depth_[static_cast<size_t>(y) * width_ + x]; }
  // Number of pixels that show a triangle.
  std::int64_t Count() const;
  // The index image as CV_32S (kNoTriangle where empty), a copy.
  cv::Mat ToMat() const;

  // Draws one projected triangle with index `id` (depth test against what is drawn).
  void Draw(const float* uv0, const float* uv1, const float* uv2, float z0, float z1, float z2,
            std::int32_t id);

 private:
  int width_ = 0, height_ = 0;
  std::vector<std::int32_t> index_;
  std::vector<float> depth_;
  cv::Rect bounds_;
};

// Per-thread projection buffers.
struct TriangleIndexScratch {
  std::vector<float> uv, depth;
};

// Draws the surface triangles of the parts in `parts` of a posed body (`world` are its world
// vertices, PoseState::WorldVertices) into `out` as seen by `camera`, with the z-buffer.
// Triangles with a vertex behind the near plane are skipped (a body is never that close).
// `out` must have the camera's size (it is not cleared: several bodies may share one image).
void RenderTriangleIndex(const camera::Camera& camera, const std::vector<Eigen::Vector3f>& world,
                         const body::SurfaceMesh& surface, const body::PartMask& parts,
                         TriangleIndexImage& out, TriangleIndexScratch& scratch);

// The part of each global triangle index (from the surface template's per-part ranges).
int TrianglePart(int triangle);

}  // namespace umbra::render
