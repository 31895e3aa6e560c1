// The velocity prediction, an addition to the thesis's sampler ([prediction] of a strategy
// file): before the first layer, every particle moves by a damped constant velocity,
// x_t = x_{t-1} + a (x_{t-1} - x_{t-2}), from the last two estimates; the diffusion of Eq. 4.19
// then spreads it. The thesis's motion model (4.2) is static (a = 0).
//
// Not on in a shipped strategy: the estimates scatter from frame to frame, so their
// differences are a poor velocity (docs/experiments.md).
#pragma once

#include <Eigen/Core>
#include <iosfwd>
#include <map>
#include <string>
#include <vector>

#include "umbra/estimate/motion_model.h"
#include "umbra/estimate/particle_set.h"
#include "umbra/estimate/partitions.h"

namespace umbra::estimate {
namespace config {
class Reader;
class Section;
}  // namespace config

struct PredictionConfig {
  // The damping a in [0, 1] by "*" (every parameter), partition or parameter name (the more
  // specific entry wins); empty or 0: the static model.
  std::map<std::string, double> velocity_damping;

  bool operator==(const PredictionConfig&) const = default;
};

// [prediction] velocity_damping = 0.8 (every parameter) or = { "*" = 0.1, lower_torso = 0.9 }.
// Throws InputError(source, "key prediction.KEY, line N") for an unknown key, a damping outside
// [0, 1] or a name that is neither "*", a partition nor a parameter.
PredictionConfig ReadPredictionSection(const config::Reader& reader,
                                       const config::Section& section);
// Writes the [prediction] section that ReadPredictionSection reads back equal (nothing for the
// default).
void WritePredictionSection(std::ostream& out, const PredictionConfig& config);

class VelocityPrediction {
 public:
  // The damping per parameter of `partitions.set()`.
  VelocityPrediction(const PredictionConfig& config, const PartitionTable& partitions);

  bool enabled() const { return (damping_.array() != 0).any(); }
  const Eigen::VectorXd& damping() const { return damping_; }
  // Moves every particle by a (x_{t-1} - x_{t-2}) (root angles' difference wrapped, Velocity of
  // `motion`), clamped into the limits, and returns that shift. `history` holds the last
  // estimates, oldest first; with fewer than two, or when not enabled, nothing moves and the
  // shift is zero.
  Eigen::VectorXd Apply(const MotionModel& motion, const std::vector<Eigen::VectorXd>& history,
                        ParticleSet& particles) const;

 private:
  Eigen::VectorXd damping_;
};

}  // namespace umbra::estimate
