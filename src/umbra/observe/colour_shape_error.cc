#include "umbra/observe/colour_shape_error.h"

#include "umbra/util/error.h"

namespace umbra::observe {

struct ColourShapeError::ThreadScratch : umbra::Evaluator::Scratch {
  ThreadScratch(const body::BodyModel& model, std::unique_ptr<Scratch> shape)
      : shape(std::move(shape)), state(model) {}
  std::unique_ptr<Scratch> shape;
  body::PoseState state;
  std::vector<render::TriangleIndexImage> images;  // per camera
  render::TriangleIndexScratch render;
};

ColourShapeError::ColourShapeError(const SilhouetteError& shape, const body::BodyModel& model,
                                   const body::ParameterSet& set, const camera::Rig& rig,
                                   const TriangleColours& colours, const ColourLut& lut,
                                   const Options& options)
    : shape_(&shape),
      model_(&model),
      set_(&set),
      rig_(&rig),
      colours_(&colours),
      lut_(&lut),
      options_(options) {
  if (!(options.pixel_weight >= 0))
    throw InputError("colour appearance", "weight", "expected a non-negative colour weight");
  const body::SurfaceTemplate& layout = body::SurfaceTemplate::Get();
  counted_.assign(layout.num_triangles(), 0);
  for (int part = 0; part < body::kNumParts; ++part)
    if (options.colour_parts.test(part))
      std::fill_n(counted_.begin() + layout.part_first_triangle(part),
                  layout.part_num_triangles(part), 1);
}

void ColourShapeError::SetFrame(std::vector<cv::Mat> voxels, std::vector<image::Mask> blocked) {
  if (voxels.size() != rig_->size() || (!blocked.empty() && blocked.size() != rig_->size()))
    throw InputError("observation", "", "colour images or blocking masks do not match the rig");
  for (size_t c = 0; c < voxels.size(); ++c) {
    const camera::Camera& cam = (*rig_)[c];
    if (voxels[c].type() != CV_16U || voxels[c].cols != cam.width() ||
        voxels[c].rows != cam.height())
      throw InputError("observation", "camera " + cam.name(),
                       "colour image does not match the calibration's size");
    if (!blocked.empty() &&
        (blocked[c].width() != cam.width() || blocked[c].height() != cam.height()))
      throw InputError("observation", "camera " + cam.name(),
                       "blocking mask does not match the calibration's size");
  }
  voxels_ = std::move(voxels);
  blocked_ = std::move(blocked);
}

std::unique_ptr<umbra::Evaluator::Scratch> ColourShapeError::NewScratch() const {
  return std::make_unique<ThreadScratch>(*model_, shape_->NewScratch());
}

void ColourShapeError::Count(body::PoseState& state, const body::PartMask& parts,
                             std::vector<render::TriangleIndexImage>& images,
                             render::TriangleIndexScratch& s, std::int64_t& drawn,
                             std::int64_t& dissimilar) const {
  if (images.size() != rig_->size()) {
    images.clear();
    for (const camera::Camera& cam : *rig_) images.emplace_back(cam.width(), cam.height());
  }
  const std::vector<Eigen::Vector3f>& world = state.WorldVertices();
  for (size_t c = 0; c < rig_->size(); ++c) {
    images[c].Clear();
    render::RenderTriangleIndex((*rig_)[c], world, model_->surface(),
                                parts | options_.occluder_parts, images[c], s);
    CountAppearance(images[c], voxels_[c], *lut_, *colours_,
                    blocked_.empty() ? nullptr : &blocked_[c], drawn, dissimilar, &counted_);
  }
}

double ColourShapeError::Error(const Eigen::VectorXd& pose, const body::PartMask& parts,
                               Scratch& scratch) const {
  auto& s = static_cast<ThreadScratch&>(scratch);
  s.shape->level = scratch.level;
  const double shape = shape_->Error(pose, parts, *s.shape);
  if (scratch.level > 0) return shape;
  const body::PartMask coloured = parts & options_.colour_parts;
  if (coloured.none() || voxels_.empty() || options_.pixel_weight == 0) return shape;
  s.state.Update(set_->ToAngles(pose));
  std::int64_t drawn = 0, dissimilar = 0;
  Count(s.state, coloured, s.images, s.render, drawn, dissimilar);
  return shape + options_.pixel_weight * static_cast<double>(dissimilar);
}

double ColourShapeError::AppearanceError(const Eigen::VectorXd& pose) const {
  if (voxels_.empty()) return 0.0;
  body::PoseState state(*model_);
  state.Update(set_->ToAngles(pose));
  std::vector<render::TriangleIndexImage> images;
  render::TriangleIndexScratch s;
  std::int64_t drawn = 0, dissimilar = 0;
  Count(state, options_.colour_parts, images, s, drawn, dissimilar);
  return drawn > 0 ? static_cast<double>(dissimilar) / drawn : 0.0;  // Eq. 5.1
}

}  // namespace umbra::observe
