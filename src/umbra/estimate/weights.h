// Particle weights from errors (thesis 4.3, Eq. 4.27-4.30) and resampling (4.1.3).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace umbra::estimate {

// Eq. 4.27: w = 1 - (e - min e) / (max e - min e) over one particle set. The best particle gets
// 1, the worst 0; when all errors are equal every weight is 1. Non-finite errors (+inf) get 0
// and are left out of min / max. Returns unnormalised weights in [0, 1].
Eigen::VectorXd ErrorWeights(const Eigen::VectorXd& errors);

// The sharpening of Eq. 4.29 (`w^beta`) or Eq. 4.30 (`1 - (1 - w^a)^b`); APF anneals by
// varying beta per layer (Alg. 4.4). Maps [0, 1] to [0, 1], keeps 0 and 1 fixed.
struct WeightFunction {
  enum class Kind { kPower, kAB };
  Kind kind = Kind::kPower;
  double beta = 8.0;  // Eq. 4.29; the thesis uses 8
  double a = 16.0;    // Eq. 4.30; the thesis uses a = 16, b = 8
  double b = 8.0;

  static WeightFunction Power(double beta) { return {Kind::kPower, beta, 16.0, 8.0}; }
  static WeightFunction AB(double a, double b) { return {Kind::kAB, 8.0, a, b}; }
  double operator()(double w) const;
  // Applies the function to every entry.
  void Apply(Eigen::VectorXd& w) const;
  bool operator==(const WeightFunction&) const = default;
};

// Scales weights to sum 1. UMBRA_CHECKs that the sum is positive and finite.
void NormalizeSum(Eigen::VectorXd& w);

// Eq. 4.28: D = 1 / sum w^2 for weights normalised to sum 1: the expected number of particles
// that survive resampling (the effective sample size), between 1 and N.
double SurvivalDiagnostic(const Eigen::VectorXd& normalized_weights);

// Survival-rate-driven annealing (4.3: "about a third of the particles survive"): the beta of
// Eq. 4.29 for which D(w^beta) / N is closest to `target_rate` (0 < rate <= 1), found by
// bisection on log(beta) within [1e-3, 1e3]. `w` are Eq. 4.27 weights. Deterministic.
double BetaForSurvival(const Eigen::VectorXd& w, double target_rate);

// Systematic (low-variance) resampling: `n` parent indices drawn with probability proportional
// to `normalized_weights`, using the single uniform offset `u01` in [0, 1). Indices come out
// sorted ascending; particle i is copied floor(n w_i) or ceil(n w_i) times.
std::vector<int> SystematicResample(const Eigen::VectorXd& normalized_weights, int n, double u01);

}  // namespace umbra::estimate
