// The retries, an addition to the thesis's sampler ([retry] of a strategy file): a frame whose
// estimate error (after the polish and the restarts) stands out from the recent frames' is
// sampled a second time from the same particle set with wider spreads, and the pass with the
// lower error wins (the first on a tie).
//
// Why: Table 3.4's spreads cannot follow a cartwheel or a pirouette, while spreads that wide
// throughout thin the particles where the body turns slowly; a second pass changes a frame only
// where it explains the silhouettes better. Measurements: docs/experiments.md.
#pragma once

#include <Eigen/Core>
#include <iosfwd>
#include <map>
#include <string>
#include <vector>

#include "umbra/estimate/partitions.h"

namespace umbra::estimate {
namespace config {
class Reader;
class Section;
}  // namespace config

struct RetryConfig {
  // Retry when the error exceeds error_ratio times the median of the last `frames` frames'
  // errors. 0: never.
  double error_ratio = 0;
  int frames = 10;
  // Factors on every step's spreads in the second pass, by parameter or partition name (as
  // [motion] sigma_scale).
  std::map<std::string, double> sigma_scale;

  bool operator==(const RetryConfig&) const = default;
};

// [retry] error_ratio = 1.0, frames = 40, sigma_scale = { "BEC.rt" = 6.0 }. Throws
// InputError(source, "key retry.KEY, line N") for an unknown key or a bad value (error_ratio
// neither 0 nor finite and at least 1, frames outside [1, 1000], a factor that is not positive
// or whose name is neither a partition nor a parameter).
RetryConfig ReadRetrySection(const config::Reader& reader, const config::Section& section);
// Writes the [retry] section that ReadRetrySection reads back equal (nothing for the default).
void WriteRetrySection(std::ostream& out, const RetryConfig& config);

// The decision to sample a frame again and the error history it is made from.
class Retry {
 public:
  // The second pass's factors per parameter of `partitions.set()`.
  Retry(const RetryConfig& config, const PartitionTable& partitions);

  bool enabled() const { return config_.error_ratio > 0; }
  // Per parameter, the factors on the spreads of the second pass (all 1 when not enabled).
  const Eigen::VectorXd& sigma_factors() const { return factors_; }
  // True when a frame with this estimate error is to be sampled again: enabled, some errors
  // recorded, and `error` above error_ratio times their median.
  bool Wants(double error) const;
  // Records a finished frame's error (when enabled), keeping the last `frames`.
  void Record(double error);
  // Replaces the recorded errors (oldest first; the last `frames` are kept), as a resumed run
  // restores them.
  void SetHistory(std::vector<double> errors);
  void Clear() { history_.clear(); }

 private:
  RetryConfig config_;
  Eigen::VectorXd factors_;
  std::vector<double> history_;  // oldest first
};

}  // namespace umbra::estimate
