// The shape error of the observation model (thesis 4.3): for a pose, the model silhouette I_P
// is rendered in every camera and compared with the observed foreground I_F,
//   e_s = sum over cameras of COUNT(XOR(I_P, I_F))          (Eq. 4.26),
// restricted to pixels outside a blocking mask when one is given (Eq. 5.5-5.6). The estimators
// turn errors into weights (Eq. 4.27-4.30).
//
// It implements umbra::Evaluator (evaluator/evaluator.h), the one interface the estimators know;
// colour appearance (5.1) and layered environment models (5.2) plug in as further evaluators or
// terms without changing the estimators.
//
// Coarse levels of detail (Evaluator::Levels, Scratch::level): level l >= 1 scores the pose
// against the observation halved l times (pyramid.h: the cameras at 1 / 2^l of the resolution,
// each foreground pixel set when at least 2 of the 4 finer pixels it covers are). The renderer's
// level of detail follows the coarser pixels by itself (a pixel is 2^l times as wide in mm), so
// a coarse silhouette is drawn with fewer, wider pieces as well as on fewer rows. Its errors are
// about 4^-l times the full level's and must not be compared with them. Level 0 is unchanged.
#pragma once

#include <memory>
#include <vector>

#include "umbra/body/body_model.h"
#include "umbra/body/pose.h"
#include "umbra/camera/rig.h"
#include "umbra/evaluator/evaluator.h"
#include "umbra/image/foreground_index.h"
#include "umbra/image/mask.h"
#include "umbra/render/silhouette.h"

namespace umbra::observe {

class SilhouetteError : public umbra::Evaluator {
 public:
  // The renderer's default level of detail (render/silhouette.h): one pixel. Measured on walk
  // 07_03 and kick 10_02 (thesis-low3, 80 frames, seeds 1-3) the mean joint error is 16.9 mm
  // both at one pixel and at full detail, with 15 % more evaluations per second at one pixel.
  static constexpr float kDefaultDetailTolerancePx = 1.0f;

  // Coarse levels at most (half, quarter resolution).
  static constexpr int kMaxCoarseLevels = 2;
  // The coarse levels draw with a larger tolerance (at least this many of their own pixels)
  // and rings of at least this many vertices (render/silhouette.h): measured with
  // bench/bench_evaluate.cc, 384x288, one thread, half resolution: 18,200 evaluations/s with
  // the full renderer, 19,800 with rings of >= 6 vertices, 25,900 with >= 4, 32,500 with >= 4
  // and 2 px (full detail: 13,200). Only the early annealing layers see them.
  static constexpr float kCoarseDetailTolerancePx = 2.0f;
  static constexpr int kCoarseMinRingVertices = 4;

  // `model`, `set` and `rig` must outlive the evaluator. The model silhouette is drawn within
  // `detail_tolerance_px` of the full surface (0 = every slice); InputError when negative.
  // `levels` (1 .. 1 + kMaxCoarseLevels) counts the levels of detail, the full one included:
  // 1 = full detail only; 2 adds the half resolution, 3 the quarter (InputError otherwise).
  SilhouetteError(const body::BodyModel& model, const body::ParameterSet& set,
                  const camera::Rig& rig, float detail_tolerance_px = kDefaultDetailTolerancePx,
                  int levels = 1);

  // The observation of one frame: a foreground mask per camera (in rig order) and optionally
  // masks of blocked pixels (set = ignored). Throws InputError when a count or size differs
  // from the rig.
  void SetFrame(const std::vector<image::Mask>& foreground,
                const std::vector<image::Mask>& blocked = {});

  std::unique_ptr<Scratch> NewScratch() const override;
  int Levels() const override { return 1 + static_cast<int>(coarse_.size()); }
  double Error(const Eigen::VectorXd& pose, const body::PartMask& parts,
               Scratch& scratch) const override;

  // The per-camera XOR counts of a pose (all parts), for diagnostics and overlays.
  std::vector<int64_t> CameraErrors(const Eigen::VectorXd& pose) const;
  // Renders the model silhouette of `pose` in camera `c` (all parts) at a level of detail
  // (0 <= level < Levels()).
  image::RowSpans Render(const Eigen::VectorXd& pose, int c, int level = 0) const;

  const camera::Rig& rig() const { return *rig_; }
  // The cameras of a level (0: rig()); 0 <= level < Levels().
  const camera::Rig& rig(int level) const { return level == 0 ? *rig_ : coarse_[level - 1].rig; }

 private:
  struct ThreadScratch;
  const body::BodyModel* model_;
  const body::ParameterSet* set_;
  const camera::Rig* rig_;
  render::SilhouetteRenderer renderer_;
  render::SilhouetteRenderer coarse_renderer_;  // the coarse levels' (decimated rings)
  std::vector<image::ForegroundIndex> foreground_;
  // Levels 1, 2, ...: the halved cameras and the foreground indices of the halved masks.
  struct CoarseLevel {
    camera::Rig rig;
    std::vector<image::ForegroundIndex> foreground;
  };
  std::vector<CoarseLevel> coarse_;
};

}  // namespace umbra::observe
