#include "umbra/observe/silhouette_error.h"

#include <algorithm>

#include "umbra/body/kinematics.h"
#include "umbra/observe/pyramid.h"
#include "umbra/util/error.h"

namespace umbra::observe {

struct SilhouetteError::ThreadScratch : umbra::Evaluator::Scratch {
  explicit ThreadScratch(const body::BodyModel& model) : state(model) {}
  body::PoseState state;  // caches the last pose: consecutive particles share most parts
  std::vector<render::PartSpanCache> caches;  // per camera: spans of unchanged parts
  std::vector<image::UnionScratch> unions;    // per camera: bit rows for the union count
  // The same for the coarse levels 1, 2, ... (their images have other sizes).
  std::vector<std::vector<render::PartSpanCache>> coarse_caches;
  std::vector<std::vector<image::UnionScratch>> coarse_unions;
  render::RenderScratch render;
  image::RowSpans spans;
};

SilhouetteError::SilhouetteError(const body::BodyModel& model, const body::ParameterSet& set,
                                 const camera::Rig& rig, float detail_tolerance_px, int levels)
    : model_(&model),
      set_(&set),
      rig_(&rig),
      renderer_(model.surface(), detail_tolerance_px),
      coarse_renderer_(model.surface(), std::max(detail_tolerance_px, kCoarseDetailTolerancePx),
                       kCoarseMinRingVertices) {
  if (levels < 1 || levels > 1 + kMaxCoarseLevels)
    throw InputError("silhouette error", "levels",
                     "expected 1 to " + std::to_string(1 + kMaxCoarseLevels) +
                         " levels of detail, got " + std::to_string(levels));
  foreground_.resize(rig.size());
  for (int l = 1; l < levels; ++l) {
    CoarseLevel level{HalfRig(l == 1 ? rig : coarse_.back().rig), {}};
    level.foreground.resize(rig.size());
    coarse_.push_back(std::move(level));
  }
}

void SilhouetteError::SetFrame(const std::vector<image::Mask>& foreground,
                               const std::vector<image::Mask>& blocked) {
  if (foreground.size() != rig_->size())
    throw InputError("observation", "",
                     std::to_string(foreground.size()) + " foreground masks for " +
                         std::to_string(rig_->size()) + " cameras");
  if (!blocked.empty() && blocked.size() != rig_->size())
    throw InputError("observation", "",
                     std::to_string(blocked.size()) + " blocking masks for " +
                         std::to_string(rig_->size()) + " cameras");
  for (size_t c = 0; c < foreground.size(); ++c) {
    const camera::Camera& cam = (*rig_)[c];
    if (foreground[c].width() != cam.width() || foreground[c].height() != cam.height())
      throw InputError("observation", "camera " + cam.name(),
                       "foreground is " + std::to_string(foreground[c].width()) + "x" +
                           std::to_string(foreground[c].height()) + ", the calibration " +
                           std::to_string(cam.width()) + "x" + std::to_string(cam.height()));
    if (blocked.empty())
      foreground_[c].Build(foreground[c]);
    else
      foreground_[c].Build(foreground[c], blocked[c]);
    // The coarse levels: each halves the one before (blocked pixels by the same rule).
    image::Mask f, b;
    for (size_t l = 0; l < coarse_.size(); ++l) {
      f = HalfMask(l == 0 ? foreground[c] : f);
      if (blocked.empty()) {
        coarse_[l].foreground[c].Build(f);
      } else {
        b = HalfMask(l == 0 ? blocked[c] : b);
        coarse_[l].foreground[c].Build(f, b);
      }
    }
  }
}

std::unique_ptr<umbra::Evaluator::Scratch> SilhouetteError::NewScratch() const {
  return std::make_unique<ThreadScratch>(*model_);
}

double SilhouetteError::Error(const Eigen::VectorXd& pose, const body::PartMask& parts,
                              Scratch& scratch) const {
  auto& s = static_cast<ThreadScratch&>(scratch);
  s.state.Update(set_->ToAngles(pose));
  if (s.caches.size() != rig_->size()) {
    s.caches.resize(rig_->size());
    s.unions.resize(rig_->size());
  }
  int64_t error = 0;
  const int level = std::clamp(scratch.level, 0, Levels() - 1);
  if (level > 0 && s.coarse_caches.size() != coarse_.size()) {
    s.coarse_caches.assign(coarse_.size(), std::vector<render::PartSpanCache>(rig_->size()));
    s.coarse_unions.assign(coarse_.size(), std::vector<image::UnionScratch>(rig_->size()));
  }
  // The level picks the renderer, the cameras, the foreground and the caches; the work is the
  // same.
  const render::SilhouetteRenderer& renderer = level == 0 ? renderer_ : coarse_renderer_;
  const camera::Rig& cameras = rig(level);
  const std::vector<image::ForegroundIndex>& foreground =
      level == 0 ? foreground_ : coarse_[level - 1].foreground;
  std::vector<render::PartSpanCache>& caches = level == 0 ? s.caches : s.coarse_caches[level - 1];
  std::vector<image::UnionScratch>& unions = level == 0 ? s.unions : s.coarse_unions[level - 1];
  for (size_t c = 0; c < rig_->size(); ++c) {
    renderer.RenderCached(cameras[c], s.state, parts, caches[c], s.render, &s.spans,
                          /*normalize=*/false);
    error += image::CountShapeOfUnion(s.spans, foreground[c], unions[c]).Xor();  // Eq. 4.26
  }
  return static_cast<double>(error);
}

std::vector<int64_t> SilhouetteError::CameraErrors(const Eigen::VectorXd& pose) const {
  ThreadScratch s(*model_);
  s.state.Update(set_->ToAngles(pose));
  std::vector<int64_t> errors;
  for (size_t c = 0; c < rig_->size(); ++c) {
    renderer_.Render((*rig_)[c], s.state.WorldVertices(), body::PartMask().set(), s.render,
                     &s.spans);
    errors.push_back(image::XorCountUnblocked(s.spans, foreground_[c]));
  }
  return errors;
}

image::RowSpans SilhouetteError::Render(const Eigen::VectorXd& pose, int c, int level) const {
  UMBRA_CHECK(level >= 0 && level < Levels(), "no such level of detail");
  ThreadScratch s(*model_);
  s.state.Update(set_->ToAngles(pose));
  (level == 0 ? renderer_ : coarse_renderer_)
      .Render(rig(level)[c], s.state.WorldVertices(), body::PartMask().set(), s.render, &s.spans);
  return s.spans;
}

}  // namespace umbra::observe
