#include "umbra/body/body_model.h"

namespace umbra::body {

Shape Shape::MeanMale() {
  Shape s;
  s.lengths = MeanMaleLengths();
  s.slice_scales = SurfaceTemplate::Get().MeanScales();
  return s;
}

BodyModel::BodyModel(const Shape& shape) : shape_(shape) {
  if (shape_.slice_scales.size() == 0) shape_.slice_scales = SurfaceTemplate::Get().MeanScales();
  for (int part = 0; part < kNumParts; ++part)
    for (int axis = 0; axis < 3; ++axis)
      offsets_[part][axis] = Part(part).offset[axis].Evaluate(shape_.lengths);
  for (int e = 0; e < kNumEndPoints; ++e)
    for (int axis = 0; axis < 3; ++axis)
      end_offsets_[e][axis] = EndPoints()[e].offset[axis].Evaluate(shape_.lengths);
  surface_ =
      std::make_shared<const SurfaceMesh>(SurfaceMesh::Build(shape_.lengths, shape_.slice_scales));
}

}  // namespace umbra::body
