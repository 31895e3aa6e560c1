// A deterministic local polish of a particle filter's estimate: compass (pattern) search of the
// observation error around a pose.
//
// A particle set of a few thousand evaluations in 41 dimensions ends several pixels of shape
// error above the minimum it surrounds (on clean simulated silhouettes the true pose scores
// 0-6 pixels, BIHS's estimate 300-1000). A compass search walks down that remaining slope one
// parameter at a time: each sweep tries +step and -step on every parameter and keeps a move that
// lowers the error; a sweep without a move halves every step. Single-parameter moves change
// one body part and its children, so an Evaluator that caches unchanged parts (3.3.3) renders
// little per trial.
#pragma once

#include <Eigen/Core>

#include "umbra/body/pose.h"
#include "umbra/estimate/evaluator.h"

namespace umbra::estimate {

struct CompassSearchOptions {
  int max_evaluations = 400;
  // Steps start at `initial_step` per parameter (0: the parameter is not searched) and the
  // search stops when every step has shrunk below min_step_fraction of its start.
  double min_step_fraction = 1.0 / 64.0;
};

struct CompassSearchResult {
  Eigen::VectorXd pose;
  double error = 0;     // of `pose`, with the full model
  int evaluations = 0;  // including the start's
};

// Searches from `start` (a pose of `set`), keeping poses inside the limits (ParameterSet::Clamp).
// Evaluates the whole model (every part) serially with one scratch: the result depends only on
// the inputs. A step vector or pose of the wrong size is a programming error (UMBRA_CHECK).
//
// `directions` (one column each, its length the first step; may have no columns) are searched
// after the parameters in every sweep, with steps halving like theirs. Coupled parameters form
// narrow valleys of the error that no single-parameter move can follow (a pelvis tilt undone by
// the lumbar spine and the hips changes only the pelvis's own outline), but a direction along
// the valley can.
CompassSearchResult CompassSearch(const Evaluator& evaluator, const body::ParameterSet& set,
                                  const Eigen::VectorXd& start, const Eigen::VectorXd& initial_step,
                                  const CompassSearchOptions& options = {},
                                  const Eigen::MatrixXd& directions = {});

// Search directions for CompassSearch from a weighted particle set around a pose: the `count`
// principal axes of the covariance `covariance` (of all parameters, as ParticleSet::Covariance)
// with the largest spreads, each `scale` standard deviations long. Fewer when the covariance
// has fewer non-zero spreads.
Eigen::MatrixXd PrincipalDirections(const Eigen::MatrixXd& covariance, int count, double scale);

}  // namespace umbra::estimate
