// The mixture motion model, an addition to the thesis's sampler ([mixture] of a strategy
// file): in the first layer of every step each particle diffuses, with probability `fraction`,
// with its motion-model sigma further multiplied by per-parameter factors. A heavy-tailed
// proposal: most particles stay where Table 3.4's limits put them, a few look for motions
// faster than the limits. The thesis's motion model (4.2) is the plain Gaussian of Eq. 4.19.
//
// It runs through the sampler's FirstLayerProposal hook (sampler.h): the choice is drawn per
// particle after its normals, so every other particle moves exactly as without the mixture.
#pragma once

#include <iosfwd>
#include <map>
#include <string>

#include "umbra/estimate/partitions.h"
#include "umbra/estimate/sampler.h"

namespace umbra::estimate {
namespace config {
class Reader;
class Section;
}  // namespace config

struct MixtureConfig {
  double fraction = 0;  // in [0, 1): the share of wide particles; 0: the plain Gaussian
  // Factors on the wide particles' sigma, by parameter or partition name (as [motion]
  // sigma_scale); needed when fraction > 0.
  std::map<std::string, double> sigma_scale;

  bool operator==(const MixtureConfig&) const = default;
};

// [mixture] fraction = 0.2, sigma_scale = { "BEC.rt" = 6.0 }. Throws InputError(source,
// "key mixture.KEY, line N") for an unknown key, a fraction outside [0, 1), a factor that is not
// positive or whose name is neither a partition nor a parameter, or a fraction above 0 without
// factors.
MixtureConfig ReadMixtureSection(const config::Reader& reader, const config::Section& section);
// Writes the [mixture] section that ReadMixtureSection reads back equal (nothing for the
// default).
void WriteMixtureSection(std::ostream& out, const MixtureConfig& config);

// The sampler's first-layer proposal for `config` on `partitions.set()` (fraction 0 when the
// mixture is off).
FirstLayerProposal MixtureProposal(const MixtureConfig& config, const PartitionTable& partitions);

}  // namespace umbra::estimate
