// The shape error with a colour appearance term for some body parts (thesis 5.1.2): the
// silhouette XOR count (Eq. 4.26) plus, when the partial model being evaluated includes a
// colour part (the thesis recommends the head, whose round silhouette says nothing about where
// the face points), the pixels of those parts whose image colour is not similar to the colour
// of the triangle drawn there (Eq. 5.1's numerator), weighted.
//
// Eq. 5.4 mixes the two terms after normalising each over the particle set (Eq. 5.2, 5.3):
// w = alpha w_s + beta w_a. The estimators normalise one error per particle (Eq. 4.27), and
// within one layer that mix equals the error e_s + (beta / alpha) (R_s / R_a) e_a, with R the
// ranges of each term over the layer. This evaluator uses e_s + k * COUNT(dissimilar) with a
// fixed pixel weight k (default beta / alpha = 0.43: a colour mismatch in a head pixel costs
// 0.43 of a silhouette pixel), i.e. it takes the two ranges as proportional to the pixels they
// count. observe::CombinedWeights is the exact Eq. 5.4 for callers that keep both errors.
#pragma once

#include <memory>
#include <vector>

#include "umbra/body/body_model.h"
#include "umbra/body/pose.h"
#include "umbra/camera/rig.h"
#include "umbra/evaluator/evaluator.h"
#include "umbra/observe/appearance.h"
#include "umbra/observe/silhouette_error.h"

namespace umbra::observe {

class ColourShapeError : public umbra::Evaluator {
 public:
  struct Options {
    body::PartMask colour_parts = body::PartMask().set(body::kKO);  // the head
    double pixel_weight = 0.3 / 0.7;                                // beta / alpha (Eq. 5.4)
    // Parts drawn into the z-buffer as occluders only (not counted): what may hide a colour
    // part, so that a hand or the neck in front of the face is not taken for a wrong face
    // colour. Default: neck, upper torso, arms and hands.
    body::PartMask occluder_parts = body::PartMask()
                                        .set(body::kSEH)
                                        .set(body::kOBW)
                                        .set(body::kOAL)
                                        .set(body::kUAL)
                                        .set(body::kHAL)
                                        .set(body::kOAR)
                                        .set(body::kUAR)
                                        .set(body::kHAR);
  };

  // Everything passed must outlive the evaluator; `colours` may keep learning between frames
  // (not during one). InputError for a negative weight.
  ColourShapeError(const SilhouetteError& shape, const body::BodyModel& model,
                   const body::ParameterSet& set, const camera::Rig& rig,
                   const TriangleColours& colours, const ColourLut& lut, const Options& options);

  // The colours of the frame (VoxelImage per camera, rig order) and the pixels where colour is
  // not compared (set = ignored, e.g. NOT I_B''; empty = none). InputError on a count or size
  // mismatch.
  void SetFrame(std::vector<cv::Mat> voxels, std::vector<image::Mask> blocked = {});

  // The shape error's levels of detail. A coarse level (Scratch::level >= 1, the early layers
  // of coarse-to-fine annealing) scores the silhouette alone at that level; the colour term,
  // which compares single pixels, joins at full detail.
  int Levels() const override { return shape_->Levels(); }
  std::unique_ptr<Scratch> NewScratch() const override;
  double Error(const Eigen::VectorXd& pose, const body::PartMask& parts,
               Scratch& scratch) const override;

  // Eq. 5.1 for a whole pose: dissimilar / drawn over the colour parts in every camera (0 when
  // nothing is drawn).
  double AppearanceError(const Eigen::VectorXd& pose) const;

 private:
  struct ThreadScratch;
  void Count(body::PoseState& state, const body::PartMask& parts,
             std::vector<render::TriangleIndexImage>& images, render::TriangleIndexScratch& s,
             std::int64_t& drawn, std::int64_t& dissimilar) const;
  const SilhouetteError* shape_;
  const body::BodyModel* model_;
  const body::ParameterSet* set_;
  const camera::Rig* rig_;
  const TriangleColours* colours_;
  const ColourLut* lut_;
  Options options_;
  std::vector<std::uint8_t> counted_;  // per triangle: of a colour part
  std::vector<cv::Mat> voxels_;
  std::vector<image::Mask> blocked_;
};

}  // namespace umbra::observe
