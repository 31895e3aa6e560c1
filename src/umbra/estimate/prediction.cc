#include "umbra/estimate/prediction.h"

#include <ostream>

#include "umbra/estimate/config_reader.h"

namespace umbra::estimate {

PredictionConfig ReadPredictionSection(const config::Reader& r, const config::Section& s) {
  r.CheckKeys(s.table(), s.key(), {"velocity_damping"});
  PredictionConfig c;
  if (const toml::node* v = s.Get("velocity_damping")) {
    auto damping = [&](const toml::node& n, const std::string& key) {
      const double a = r.Number(n, key);
      if (!(a >= 0 && a <= 1))
        r.Fail(key, &n, "must lie in [0, 1] (got " + config::Format(a) + ")");
      return a;
    };
    const std::string key = s.Key("velocity_damping");
    if (v->is_table()) {
      for (auto&& [k, a] : *v->as_table())
        c.velocity_damping[std::string(k.str())] = damping(a, key + "." + std::string(k.str()));
      r.CheckNames(c.velocity_damping, key, v, true);
    } else {
      c.velocity_damping["*"] = damping(*v, key);
    }
  }
  return c;
}

void WritePredictionSection(std::ostream& o, const PredictionConfig& c) {
  if (c == PredictionConfig{}) return;
  o << "[prediction]\nvelocity_damping = " << config::InlineTable(c.velocity_damping) << "\n\n";
}

VelocityPrediction::VelocityPrediction(const PredictionConfig& config,
                                       const PartitionTable& partitions)
    : damping_(ValuesByName(partitions, config.velocity_damping, 0.0)) {}

Eigen::VectorXd VelocityPrediction::Apply(const MotionModel& motion,
                                          const std::vector<Eigen::VectorXd>& history,
                                          ParticleSet& particles) const {
  const body::ParameterSet& set = motion.set();
  if (history.size() != 2 || !enabled()) return Eigen::VectorXd::Zero(set.size());
  const Eigen::VectorXd shift = damping_.cwiseProduct(motion.Velocity(history[1], history[0]));
  for (int i = 0; i < particles.size(); ++i) {
    Eigen::VectorXd x = particles.states().col(i) + shift;
    set.Clamp(x);
    particles.states().col(i) = x;
  }
  return shift;
}

}  // namespace umbra::estimate
