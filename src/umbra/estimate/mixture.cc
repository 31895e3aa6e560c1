#include "umbra/estimate/mixture.h"

#include <ostream>

#include "umbra/estimate/config_reader.h"

namespace umbra::estimate {

MixtureConfig ReadMixtureSection(const config::Reader& r, const config::Section& s) {
  r.CheckKeys(s.table(), s.key(), {"fraction", "sigma_scale"});
  MixtureConfig c;
  if (const toml::node* v = s.Get("fraction")) {
    const double f = r.Number(*v, s.Key("fraction"));
    if (!(f >= 0 && f < 1))
      r.Fail(s.Key("fraction"), v, "must lie in [0, 1) (got " + config::Format(f) + ")");
    c.fraction = f;
  }
  if (const toml::node* v = s.Get("sigma_scale"))
    c.sigma_scale = r.Factors(*v, s.Key("sigma_scale"));
  if (c.fraction > 0 && c.sigma_scale.empty())
    r.Fail(s.Key("sigma_scale"), &s.node(),
           "a table of factors is needed when " + s.Key("fraction") + " is above 0");
  return c;
}

void WriteMixtureSection(std::ostream& o, const MixtureConfig& c) {
  if (c == MixtureConfig{}) return;
  o << "[mixture]\nfraction = " << config::Format(c.fraction) << "\n";
  if (!c.sigma_scale.empty()) o << "sigma_scale = " << config::InlineTable(c.sigma_scale) << "\n";
  o << "\n";
}

FirstLayerProposal MixtureProposal(const MixtureConfig& config, const PartitionTable& partitions) {
  FirstLayerProposal p;
  p.fraction = config.fraction;
  p.factors = ValuesByName(partitions, config.sigma_scale, 1.0);
  return p;
}

}  // namespace umbra::estimate
