#include "umbra/estimate/partitions.h"

#include <algorithm>
#include <set>

#include "umbra/body/skeleton.h"
#include "umbra/util/error.h"

namespace umbra::estimate {
namespace {

bool KnownToSomeSet(std::string_view name) {
  for (std::string_view set : body::ParameterSet::Names())
    if (body::ParameterSet::Get(set).Find(name) >= 0) return true;
  return false;
}

}  // namespace

PartitionTable::PartitionTable(const std::vector<PartitionDef>& defs, const body::ParameterSet& set,
                               const std::string& source)
    : set_(&set), part_params_(body::kNumParts) {
  for (int i = 0; i < set.size(); ++i)
    for (int part : set.MovedParts(i)) part_params_[part].push_back(i);
  for (int part = 0; part < body::kNumParts; ++part)  // topological order: parents first
    if (part_params_[part].empty() && body::Part(part).parent >= 0)
      part_params_[part] = part_params_[body::Part(part).parent];

  std::vector<int> owner(set.size(), -1);
  std::set<std::string> names;
  for (size_t k = 0; k < defs.size(); ++k) {
    const PartitionDef& d = defs[k];
    const std::string where = "key partition[" + std::to_string(k) + "]";
    if (d.name.empty()) throw InputError(source, where + ".name", "missing or empty name");
    if (d.name == "*") throw InputError(source, where + ".name", "'*' is reserved (whole state)");
    if (!names.insert(d.name).second)
      throw InputError(source, where + ".name", "duplicate partition name '" + d.name + "'");
    Partition p;
    p.name = d.name;
    for (size_t j = 0; j < d.parameters.size(); ++j) {
      const std::string& pn = d.parameters[j];
      const std::string pwhere = where + ".parameters[" + std::to_string(j) + "]";
      const int idx = set.Find(pn);
      if (idx < 0) {
        if (!KnownToSomeSet(pn))
          throw InputError(source, pwhere,
                           "unknown parameter '" + pn +
                               "' (expected a ParameterSet name such as BEC.x, LS.qt, OSL.rn)");
        continue;  // valid, but not part of this set
      }
      if (owner[idx] >= 0)
        throw InputError(source, pwhere,
                         "parameter '" + pn + "' is already in partition '" +
                             partitions_[owner[idx]].name + "'");
      owner[idx] = static_cast<int>(k);
      p.params.push_back(idx);
    }
    std::sort(p.params.begin(), p.params.end());
    if (!d.parts.empty()) {
      for (size_t j = 0; j < d.parts.size(); ++j) {
        const int part = body::FindPart(d.parts[j]);
        if (part < 0)
          throw InputError(source, where + ".parts[" + std::to_string(j) + "]",
                           "unknown body part '" + d.parts[j] + "'");
        p.parts.set(part);
      }
    } else {
      p.parts = PartsOf(p.params);
    }
    partitions_.push_back(std::move(p));
  }
}

const Partition* PartitionTable::Find(std::string_view name) const {
  for (const Partition& p : partitions_)
    if (p.name == name) return &p;
  return nullptr;
}

std::vector<int> PartitionTable::Uncovered() const {
  std::vector<bool> covered(set_->size(), false);
  for (const Partition& p : partitions_)
    for (int i : p.params) covered[i] = true;
  std::vector<int> out;
  for (int i = 0; i < set_->size(); ++i)
    if (!covered[i]) out.push_back(i);
  return out;
}

body::PartMask PartitionTable::PartsOf(const std::vector<int>& params) const {
  body::PartMask mask;
  for (int part = 0; part < body::kNumParts; ++part)
    for (int i : part_params_[part])
      if (std::find(params.begin(), params.end(), i) != params.end()) {
        mask.set(part);
        break;
      }
  return mask;
}

Eigen::VectorXd ValuesByName(const PartitionTable& table,
                             const std::map<std::string, double>& values, double fallback) {
  const body::ParameterSet& set = table.set();
  Eigen::VectorXd v = Eigen::VectorXd::Constant(set.size(), fallback);
  if (auto it = values.find("*"); it != values.end()) v.setConstant(it->second);
  for (const auto& [name, value] : values)
    if (const Partition* part = table.Find(name))
      for (int i : part->params) v[i] = value;
  for (const auto& [name, value] : values)
    if (const int i = set.Find(name); i >= 0 && table.Find(name) == nullptr) v[i] = value;
  return v;
}

}  // namespace umbra::estimate
