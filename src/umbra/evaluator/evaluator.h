// The interface between the estimators and an observation model (thesis 4.3, 5.1, 5.2).
//
// A header-only target of its own (umbra::evaluator): the estimators (estimate/) search with
// it and the observation models (observe/) implement it, and neither links the other.
//
// An Evaluator scores one pose: the error of Eq. 4.26 (XOR pixel count), a colour-weighted
// error (Eq. 5.4), a layered-environment error (Eq. 5.5-5.9), or a synthetic error in tests.
// The estimators only compare errors of particles of one layer with each other (Eq. 4.27), so
// any non-negative error whose minimum marks the best pose works; lower is better.
//
// Levels of detail (coarse to fine): an evaluator may score a pose more cheaply at a coarser
// level (level 1, 2, ...: e.g. the silhouettes at half and quarter resolution), which the
// estimators use for the early annealing layers. Errors of different levels are on different
// scales and are never compared with each other; everything that keeps or compares absolute
// errors across layers or frames (the final estimate's error, retry thresholds) uses level 0.
#pragma once

#include <Eigen/Core>
#include <memory>

#include "umbra/body/kinematics.h"

namespace umbra {

class Evaluator {
 public:
  virtual ~Evaluator() = default;

  // Per-thread working memory (render buffers, pose caches). The estimators create one per
  // worker thread and reuse it for every particle that thread evaluates during a frame step.
  // Particles reach a thread in the order of their resampled parents (systematic resampling
  // keeps parents sorted), so consecutive poses usually share most parts: a scratch that caches
  // the last pose (e.g. body::PoseState, 3.3.3) recomputes only what changed.
  struct Scratch {
    virtual ~Scratch() = default;
    // The level of detail Error() scores at: 0 = full detail, 1 .. Levels() - 1 coarser. The
    // caller sets it before evaluating; an evaluator clamps it to its own levels (one with a
    // single level ignores it).
    int level = 0;
  };
  virtual std::unique_ptr<Scratch> NewScratch() const = 0;

  // The levels of detail this evaluator scores at (Scratch::level); 1 = full detail only.
  virtual int Levels() const { return 1; }

  // The error of `pose` (a vector of the estimator's ParameterSet) for the body parts in
  // `parts` only: partitioned sampling (4.4.2) draws a partial model of the parts estimated so
  // far. Must be thread-safe for distinct Scratch objects and deterministic (the same inputs
  // give the same error, whatever the scratch's history). May return +inf for an impossible
  // pose; must not return NaN.
  virtual double Error(const Eigen::VectorXd& pose, const body::PartMask& parts,
                       Scratch& scratch) const = 0;
};

}  // namespace umbra
