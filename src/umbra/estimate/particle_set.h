// A weighted particle set S = {<x_i, w_i>} (thesis 4.1.3, Eq. 4.15).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace umbra::estimate {

class ParticleSet {
 public:
  ParticleSet() = default;
  // `n` copies of `pose` with equal weights and unknown (+inf) errors.
  static ParticleSet Uniform(const Eigen::VectorXd& pose, int n);

  int size() const { return static_cast<int>(states_.cols()); }
  int dim() const { return static_cast<int>(states_.rows()); }
  bool empty() const { return states_.cols() == 0; }

  // Particle i is column i (dim x size).
  Eigen::MatrixXd& states() { return states_; }
  const Eigen::MatrixXd& states() const { return states_; }
  // The raw errors of the last evaluation (Eq. 4.26), +inf when not evaluated.
  Eigen::VectorXd& errors() { return errors_; }
  const Eigen::VectorXd& errors() const { return errors_; }
  // Normalised weights (sum 1).
  Eigen::VectorXd& weights() { return weights_; }
  const Eigen::VectorXd& weights() const { return weights_; }

  // Resizes all three arrays; contents are unspecified.
  void Resize(int dim, int n);
  // Appends all particles of `other` (same dim); weights are kept as they are, so callers
  // re-weight the union (BIHS merge, Fig. 4.13).
  void Append(const ParticleSet& other);

  // Index of the lowest error (ties: lowest index); the highest weight when no error is known.
  int BestIndex() const;
  // Eq. 4.28 of the current weights.
  double Survival() const;

  // Weighted mean (Eq. 4.18). Components flagged in `wraps` are angles on a circle: they are
  // averaged as offsets from the best particle wrapped into (-pi, pi]. `wraps` may be empty.
  Eigen::VectorXd Mean(const std::vector<bool>& wraps = {}) const;
  // Weighted covariance of the components `params` about `mean` (unbiased for reliability
  // weights: divides by 1 - sum w^2, which gives Eq. 4.33 for equal weights). Wrapped
  // components use wrapped differences. Returns a params.size() square matrix (zero when the
  // set holds a single effective particle).
  Eigen::MatrixXd Covariance(const Eigen::VectorXd& mean, const std::vector<int>& params,
                             const std::vector<bool>& wraps = {}) const;

 private:
  Eigen::MatrixXd states_;
  Eigen::VectorXd errors_;
  Eigen::VectorXd weights_;
};

}  // namespace umbra::estimate
