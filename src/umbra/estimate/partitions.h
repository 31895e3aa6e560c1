// Partitions of the pose space for partitioned sampling (thesis 4.4.2, 4.6.1.3).
//
// A partition is a named list of parameters (by ParameterSet names such as "OSL.rn", "US.qb",
// "BEC.x") plus the body parts it brings into the partial model. Partitions are data
// (data/schedules/partitions.toml); names absent from the chosen parameter set are skipped, so
// one file serves the raw / full / tracking / upright sets.
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "umbra/body/kinematics.h"
#include "umbra/body/pose.h"

namespace umbra::estimate {

// A partition as written in the file.
struct PartitionDef {
  std::string name;
  std::vector<std::string> parameters;
  std::vector<std::string> parts;  // optional override of the drawn parts (part names)
  bool operator==(const PartitionDef&) const = default;
};

// A partition resolved against one ParameterSet.
struct Partition {
  std::string name;
  std::vector<int> params;  // indices into the set, ascending
  body::PartMask parts;     // parts it draws (see PartitionTable)
};

class PartitionTable {
 public:
  PartitionTable() = default;
  // Resolves `defs` for `set`. A part is drawn by a partition when one of the parameters that
  // move it directly (ParameterSet::MovedParts) belongs to the partition; parts without any
  // parameter in the set (thorax, eyes, feet or hands in `tracking`) follow their parent.
  // `parts` in a definition replaces that rule. Throws InputError(source, "key partition[i]...")
  // for an empty or duplicate name, a parameter name unknown to every parameter set, a
  // parameter listed in two partitions, or an unknown part name.
  PartitionTable(const std::vector<PartitionDef>& defs, const body::ParameterSet& set,
                 const std::string& source);

  const body::ParameterSet& set() const { return *set_; }
  // All partitions in file order, including ones left empty by the set.
  const std::vector<Partition>& partitions() const { return partitions_; }
  // The partition of that name, or nullptr.
  const Partition* Find(std::string_view name) const;
  // Parameters of the set that no partition holds (partitioned strategies reject them).
  std::vector<int> Uncovered() const;
  // Parts drawn when exactly the parameters `params` have been estimated (the rule above).
  body::PartMask PartsOf(const std::vector<int>& params) const;

 private:
  const body::ParameterSet* set_ = nullptr;
  std::vector<Partition> partitions_;
  // For each part, the parameters that decide whether it is drawn (own or inherited).
  std::vector<std::vector<int>> part_params_;
};

// A value per parameter of `table.set()` from a table by name (a strategy's sigma_scale or
// velocity_damping): `fallback`, then "*" (every parameter), then each partition's value on its
// parameters, then single parameters' own values (which win). Names of neither kind in the set
// are skipped.
Eigen::VectorXd ValuesByName(const PartitionTable& table,
                             const std::map<std::string, double>& values, double fallback);

}  // namespace umbra::estimate
