// BodyModel: one subject's shape (inner lengths + outer surface), immutable once built.
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>

#include "umbra/body/skeleton.h"
#include "umbra/body/surface.h"

namespace umbra::body {

using Lengths = Eigen::Matrix<double, kNumLengths, 1>;

// The shape parameters phi = (phi_I, phi_O) of Eq. 3.13: inner lengths l1..l43 (mm) and six
// scale factors per surface slice (mm, order t+, t-, n+, n-, b+, b-; Eq. 3.15).
struct Shape {
  Lengths lengths = MeanMaleLengths();
  Eigen::VectorXd slice_scales;  // 6 * SurfaceTemplate::Get().num_slices(); empty = template

  static Shape MeanMale();
};

class BodyModel {
 public:
  explicit BodyModel(const Shape& shape = Shape::MeanMale());

  const Shape& shape() const { return shape_; }
  const Lengths& lengths() const { return shape_.lengths; }
  // t_bp of Eq. 3.2 in the parent's frame (Table 3.2), mm.
  const Eigen::Vector3d& offset(int part) const { return offsets_[part]; }
  // End point offsets in their part's frame (Table 3.2, lower right), mm.
  const Eigen::Vector3d& end_point_offset(int point) const { return end_offsets_[point]; }
  const SurfaceMesh& surface() const { return *surface_; }

 private:
  Shape shape_;
  std::array<Eigen::Vector3d, kNumParts> offsets_;
  std::array<Eigen::Vector3d, kNumEndPoints> end_offsets_;
  std::shared_ptr<const SurfaceMesh> surface_;
};

}  // namespace umbra::body
