// The outer surface of the model (thesis 3.1.2): vertices on slices in slice coordinate systems
// local to each body part, each slice scaled by six factors (t+, t-, n+, n-, b+, b-), one fixed
// closed triangulation per part, torsion of limb slices (Eq. 3.16).
//
// RAMSIS's own mesh is proprietary; SurfaceTemplate is umbra's anthropometric substitute, built
// the same way. A vertex is stored as unit-free relative coordinates in its slice; the shape's
// six scales per slice turn them into millimetres (the scale of the side the coordinate points
// to), and the slice origin is a formula of the inner lengths, like a joint offset.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "umbra/body/skeleton.h"

namespace umbra::body {

// One slice of the template.
struct SliceDefinition {
  std::string name;  // e.g. "OSL.3"
  int part;          // body part whose frame holds the slice
  // Slice origin in the part frame, mm, from the inner lengths (like Table 3.2 offsets):
  // origin = sum of terms, one per axis.
  std::array<LengthTerm, 3> origin;
  double tau;  // torsion factor in [0, 1] (Eq. 3.16): 0 at the part origin, 1 at the next joint
  Eigen::Matrix<double, 6, 1> mean_scales;  // mean male scales t+, t-, n+, n-, b+, b- (mm)
};

// The fixed, shape-independent structure of the surface: slices, relative vertex positions,
// triangles. A singleton: every BodyModel shares it.
class SurfaceTemplate {
 public:
  static const SurfaceTemplate& Get();

  int num_slices() const { return static_cast<int>(slices_.size()); }
  int num_vertices() const { return static_cast<int>(vertex_slice_.size()); }
  int num_triangles() const { return static_cast<int>(triangles_.size()); }
  const std::vector<SliceDefinition>& slices() const { return slices_; }
  // Relative vertex position in its slice's axes (t, n, b), each component in [-1, 1].
  const std::vector<Eigen::Vector3d>& relative_vertices() const { return relative_; }
  const std::vector<int>& vertex_slice() const { return vertex_slice_; }
  const std::vector<Eigen::Vector3i>& triangles() const { return triangles_; }
  // Vertex and triangle ranges [first, first + count) of each part; triangles of a part only
  // use that part's vertices, and each part's mesh is closed.
  int part_first_vertex(int part) const { return part_first_vertex_[part]; }
  int part_num_vertices(int part) const { return part_num_vertices_[part]; }
  int part_first_triangle(int part) const { return part_first_triangle_[part]; }
  int part_num_triangles(int part) const { return part_num_triangles_[part]; }
  // The mean male slice scales, 6 per slice.
  Eigen::VectorXd MeanScales() const;

 private:
  SurfaceTemplate();
  std::vector<SliceDefinition> slices_;
  std::vector<Eigen::Vector3d> relative_;
  std::vector<int> vertex_slice_;
  std::vector<Eigen::Vector3i> triangles_;
  std::array<int, kNumParts> part_first_vertex_{}, part_num_vertices_{};
  std::array<int, kNumParts> part_first_triangle_{}, part_num_triangles_{};
};

// The surface of one subject: the template with the subject's lengths and slice scales applied.
struct SurfaceMesh {
  // Vertex positions in their part frame (before torsion), mm, float for the hot path.
  std::vector<Eigen::Vector3f> local_vertices;
  // Slice origins in the part frame; torsion rotates a slice about the part's t axis.
  std::vector<int> vertex_slice;
  std::vector<float> slice_tau;
  std::vector<int> slice_part;
  std::vector<Eigen::Vector3i> triangles;
  const SurfaceTemplate* layout = nullptr;

  // Builds the mesh of a subject. `slice_scales` has 6 per slice (empty: the template's mean).
  // Throws InputError("shape", ...) when a scale is not positive or the size is wrong.
  static SurfaceMesh Build(const Eigen::Matrix<double, kNumLengths, 1>& lengths,
                           const Eigen::VectorXd& slice_scales);
};

}  // namespace umbra::body
