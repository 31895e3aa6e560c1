// Internal to the estimate module (not installed for other modules; include it only from
// estimate/*.cc): the pieces the strategy parser (strategy.cc) and the section parsers of the
// extensions (polish.cc, restarts.cc, retry.cc, mixture.cc, prediction.cc) share to read and
// write strategy files.
//
// Every check fails with InputError(source, "key KEY, line N", what was expected), where KEY is
// the dotted path of the value in the file ("polish.starts", "schedule.full.beta[2]").
#pragma once

#include <toml++/toml.h>

#include <cstdint>
#include <initializer_list>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace umbra::estimate::config {

// Typed access to the values of one strategy file, named `source` in errors. Knows the
// partition names of the strategy (SetPartitionNames), so that tables by name can be checked.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}
  const std::string& source() const { return source_; }

  // Throws InputError(source, "key KEY[, line N]", what); the line is `n`'s when known.
  [[noreturn]] void Fail(const std::string& key, const toml::node* n,
                         const std::string& what) const;
  // Fails on a key of `t` that is not in `allowed` (`prefix` is the table's own key, "" for the
  // top level).
  void CheckKeys(const toml::table& t, const std::string& prefix,
                 std::initializer_list<std::string_view> allowed) const;
  static std::string Join(const std::string& prefix, const std::string& key);

  double Number(const toml::node& n, const std::string& key) const;  // finite
  double PositiveNumber(const toml::node& n, const std::string& key) const;
  std::int64_t Integer(const toml::node& n, const std::string& key) const;
  int PositiveInt(const toml::node& n, const std::string& key) const;  // in [1, 10^8]
  int IntegerIn(const toml::node& n, const std::string& key, int lo, int hi) const;
  std::string String(const toml::node& n, const std::string& key) const;
  bool Bool(const toml::node& n, const std::string& key) const;
  const toml::table& Table(const toml::node& n, const std::string& key) const;
  const toml::array& Array(const toml::node& n, const std::string& key) const;
  // A number (returned as one entry, *scalar = true) or a non-empty array of numbers, all
  // positive.
  std::vector<double> PositiveNumbers(const toml::node& n, const std::string& key,
                                      bool* scalar) const;
  std::vector<std::string> Strings(const toml::node& n, const std::string& key) const;
  // A table of positive factors by name ({ "BEC.rt" = 6, head = 0.5 }), each name a partition
  // of the strategy or a parameter (KnownName).
  std::map<std::string, double> Factors(const toml::node& n, const std::string& key) const;

  // The partitions of the strategy being read; KnownName accepts them besides parameters.
  void SetPartitionNames(std::vector<std::string> names) { partitions_ = std::move(names); }
  // A parameter of any ParameterSet or one of the partitions.
  bool KnownName(std::string_view name) const;
  // Fails when an entry of a table by name is neither a partition nor a parameter (nor "*",
  // every parameter, when `star`): key KEY.NAME.
  void CheckNames(const std::map<std::string, double>& table, const std::string& key,
                  const toml::node* where, bool star) const;

 private:
  std::string source_;
  std::vector<std::string> partitions_;
};

// One [section] of a strategy file: the table at `key` ("polish"), which must be a table.
class Section {
 public:
  Section(const Reader& reader, const toml::node& node, std::string key)
      : node_(node), table_(reader.Table(node, key)), key_(std::move(key)) {}
  const toml::node& node() const { return node_; }
  const toml::table& table() const { return table_; }
  // The value of `name`, or nullptr.
  const toml::node* Get(std::string_view name) const { return table_.get(name); }
  // "section.name", for errors.
  std::string Key(std::string_view name) const { return key_ + "." + std::string(name); }
  const std::string& key() const { return key_; }

 private:
  const toml::node& node_;
  const toml::table& table_;
  std::string key_;
};

// ---- Writing -------------------------------------------------------------------------------

std::string Format(double v);  // 17 significant digits: reads back to the same double
std::string Quote(const std::string& s);
std::string InlineTable(const std::map<std::string, double>& table);  // { "BEC.rt" = 6, a = 1 }
std::string Numbers(const std::vector<double>& v);                    // [1, 0.5]
std::string Names(const std::vector<std::string>& v);                 // ["a", "b"]

// ---- Names ---------------------------------------------------------------------------------

// A parameter name of any ParameterSet (BEC.x, LS.qt, OSL.rn, ...).
bool KnownParameter(std::string_view name);
// "a + b" -> {"a", "b"} (SplitSum), failing at `key` on an empty name.
std::vector<std::string> SplitPartitions(const Reader& r, const std::string& text,
                                         const toml::node* n, const std::string& key);

}  // namespace umbra::estimate::config
