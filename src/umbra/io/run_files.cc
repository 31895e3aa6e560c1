#include "umbra/io/run_files.h"

#include <charconv>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "umbra/util/atomic_file.h"
#include "umbra/util/error.h"

namespace umbra::io {
namespace {

constexpr char kCheckpointMagic[8] = {'U', 'M', 'B', 'R', 'A', 'C', 'K', '4'};
constexpr char kSceneCheckpointMagic[8] = {'U', 'M', 'B', 'R', 'A', 'S', 'C', '1'};
constexpr char kEstimatesMagic[8] = {'U', 'M', 'B', 'R', 'A', 'E', 'S', '1'};
constexpr const char* kStatsHeader =
    "frame,evaluations,seconds,survival,best_error,layers,restarts,estimate_error,retried";

int CountFields(const std::string& line) {
  int n = 1;
  for (char c : line) n += c == ',';
  return n;
}

}  // namespace

void WriteRunSettings(const std::filesystem::path& path, const nlohmann::json& settings) {
  WriteFileAtomically(path, settings.dump(1) + "\n");
}

nlohmann::json ReadRunSettings(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw InputError(path.string(), "", "missing; cannot resume");
  const std::string text = ReadWholeFile(path);
  nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object())
    throw InputError(path.string(), "", "is not a JSON object of run settings; cannot resume");
  return j;
}

void CheckSameRunSettings(const std::filesystem::path& path, const nlohmann::json& previous,
                          const nlohmann::json& current) {
  for (const auto& [key, value] : current.items()) {
    if (key == kCaptureDigestKey) {
      // Runs of an umbra before the digest have no such key: they still resume (on the path's
      // word alone, as they always did).
      if (!previous.contains(key)) continue;
      if (previous[key] != value)
        throw InputError(path.string(), "key " + key,
                         "the capture changed since the run began (capture.toml, a calibration "
                         "or the frames of the run differ: digest " +
                             previous[key].dump() + " then, " + value.dump() +
                             " now); cannot resume: track it afresh without --resume, or into "
                             "another --out");
      continue;
    }
    const nlohmann::json before = previous.value(key, nlohmann::json());
    if (before != value)
      throw InputError(path.string(), "key " + key,
                       "the earlier run used " + before.dump() + ", this one " + value.dump() +
                           "; cannot resume");
  }
}

std::string EncodeCheckpoint(const Checkpoint& c) {
  const int dim = static_cast<int>(c.states.rows()), n = static_cast<int>(c.states.cols());
  UMBRA_CHECK(c.weights.size() == n && c.errors.size() == n, "one weight and error per particle");
  std::string out(kCheckpointMagic, 8);
  auto put = [&](const void* data, size_t bytes) {
    out.append(static_cast<const char*>(data), bytes);
  };
  const std::int32_t header[3] = {c.frame, dim, n};
  put(header, sizeof header);
  put(c.states.data(), sizeof(double) * c.states.size());
  put(c.weights.data(), sizeof(double) * n);
  put(c.errors.data(), sizeof(double) * n);
  return out;
}

Checkpoint DecodeCheckpoint(const std::string& bytes, const std::string& source) {
  std::int32_t header[3];
  if (bytes.size() >= 8 && bytes.compare(0, 8, kSceneCheckpointMagic, 8) == 0)
    throw InputError(source, "",
                     "is the checkpoint of a scene run (several subjects, --appearance or "
                     "--layers); resume it with the options it was started with");
  if (bytes.size() < 8 + sizeof header || bytes.compare(0, 8, kCheckpointMagic, 8) != 0)
    throw InputError(source, "", "not an umbra checkpoint (version 4); cannot resume");
  std::memcpy(header, bytes.data() + 8, sizeof header);
  const std::int64_t dim = header[1], n = header[2];
  if (dim <= 0 || n <= 0) throw InputError(source, "", "truncated checkpoint; cannot resume");
  const std::uint64_t need =
      8 + sizeof header + sizeof(double) * static_cast<std::uint64_t>(dim * n + 2 * n);
  if (bytes.size() != need) throw InputError(source, "", "truncated checkpoint; cannot resume");
  Checkpoint c;
  c.frame = header[0];
  c.states.resize(dim, n);
  c.weights.resize(n);
  c.errors.resize(n);
  const char* p = bytes.data() + 8 + sizeof header;
  std::memcpy(c.states.data(), p, sizeof(double) * dim * n);
  p += sizeof(double) * dim * n;
  std::memcpy(c.weights.data(), p, sizeof(double) * n);
  p += sizeof(double) * n;
  std::memcpy(c.errors.data(), p, sizeof(double) * n);
  return c;
}

EstimateLogWriter::EstimateLogWriter(const std::filesystem::path& path, int dim, bool append)
    : path_(path),
      dim_(dim),
      out_(path, std::ios::binary | (append ? std::ios::app : std::ios::trunc)) {
  UMBRA_CHECK(dim > 0, "an estimate has at least one parameter");
  if (!out_) throw InputError(path.string(), "", "cannot be opened for writing");
  if (!append) {
    const std::int32_t d = dim;
    out_.write(kEstimatesMagic, 8);
    out_.write(reinterpret_cast<const char*>(&d), sizeof d);
    out_.flush();
  }
}

void EstimateLogWriter::Write(const EstimateRecord& r) {
  UMBRA_CHECK(r.pose.size() == dim_, "estimate of another dimension");
  const std::int32_t frame = r.frame;
  out_.write(reinterpret_cast<const char*>(&frame), sizeof frame);
  out_.write(reinterpret_cast<const char*>(&r.error), sizeof r.error);
  out_.write(reinterpret_cast<const char*>(r.pose.data()), sizeof(double) * dim_);
  out_.flush();
  if (!out_) throw InputError(path_.string(), "", "cannot be written (disk full?)");
}

std::vector<EstimateRecord> ReadEstimateLog(const std::filesystem::path& path, int dim,
                                            int first_frame, int last_frame, bool backward) {
  if (!std::filesystem::exists(path)) throw InputError(path.string(), "", "missing; cannot resume");
  const std::string bytes = ReadWholeFile(path);
  const size_t header = 8 + sizeof(std::int32_t);
  std::int32_t file_dim = 0;
  if (bytes.size() < header || bytes.compare(0, 8, kEstimatesMagic, 8) != 0)
    throw InputError(path.string(), "", "not an umbra estimate log; cannot resume");
  std::memcpy(&file_dim, bytes.data() + 8, sizeof file_dim);
  if (file_dim != dim)
    throw InputError(path.string(), "",
                     "holds poses of " + std::to_string(file_dim) + " parameters, the run's set " +
                         std::to_string(dim) + "; cannot resume");
  const size_t record = sizeof(std::int32_t) + sizeof(double) * (1 + static_cast<size_t>(dim));
  const int step = backward ? -1 : 1;
  const int wanted = (last_frame - first_frame) * step + 1;
  std::vector<EstimateRecord> records;
  const char* p = bytes.data() + header;
  for (int k = 0; k < wanted; ++k, p += record) {
    if (header + (k + 1) * record > bytes.size())
      throw InputError(path.string(), "frame " + std::to_string(first_frame + step * k),
                       "missing (the log ends before the checkpoint's frame " +
                           std::to_string(last_frame) + "); cannot resume");
    EstimateRecord r;
    std::memcpy(&r.frame, p, sizeof(std::int32_t));
    std::memcpy(&r.error, p + sizeof(std::int32_t), sizeof(double));
    r.pose.resize(dim);
    std::memcpy(r.pose.data(), p + sizeof(std::int32_t) + sizeof(double), sizeof(double) * dim);
    if (r.frame != first_frame + step * k)
      throw InputError(path.string(), "record " + std::to_string(k),
                       "holds frame " + std::to_string(r.frame) + " where frame " +
                           std::to_string(first_frame + step * k) + " belongs; cannot resume");
    records.push_back(std::move(r));
  }
  const size_t keep = header + static_cast<size_t>(wanted) * record;
  if (bytes.size() != keep) std::filesystem::resize_file(path, keep);
  return records;
}

void WriteCheckpoint(const std::filesystem::path& path, const Checkpoint& checkpoint) {
  WriteFileAtomically(path, EncodeCheckpoint(checkpoint));
}

Checkpoint ReadCheckpoint(const std::filesystem::path& path) {
  return DecodeCheckpoint(ReadWholeFile(path), path.string());
}

std::string EncodeSceneCheckpoint(const SceneCheckpoint& c) {
  UMBRA_CHECK(c.subjects.size() == c.people.size(), "one particle set per subject");
  std::string out(kSceneCheckpointMagic, 8);
  auto put_int = [&](std::int32_t v) { out.append(reinterpret_cast<const char*>(&v), sizeof v); };
  auto put_doubles = [&](const double* data, Eigen::Index n) {
    out.append(reinterpret_cast<const char*>(data), sizeof(double) * n);
  };
  put_int(c.frame);
  put_int(static_cast<std::int32_t>(c.people.size()));
  for (size_t k = 0; k < c.people.size(); ++k) {
    const Checkpoint& p = c.people[k];
    const auto dim = p.states.rows(), n = p.states.cols();
    UMBRA_CHECK(p.weights.size() == n && p.errors.size() == n, "one weight and error per particle");
    put_int(static_cast<std::int32_t>(c.subjects[k].size()));
    out += c.subjects[k];
    put_int(static_cast<std::int32_t>(dim));
    put_int(static_cast<std::int32_t>(n));
    put_doubles(p.states.data(), p.states.size());
    put_doubles(p.weights.data(), n);
    put_doubles(p.errors.data(), n);
  }
  return out;
}

SceneCheckpoint DecodeSceneCheckpoint(const std::string& bytes, const std::string& source) {
  if (bytes.size() >= 8 && bytes.compare(0, 8, kCheckpointMagic, 8) == 0)
    throw InputError(source, "",
                     "is the checkpoint of a one-person run (one subject, no --appearance or "
                     "--layers); resume it with the options it was started with");
  if (bytes.size() < 8 || bytes.compare(0, 8, kSceneCheckpointMagic, 8) != 0)
    throw InputError(source, "", "not an umbra scene checkpoint (version 1); cannot resume");
  size_t at = 8;
  auto truncated = [&] {
    return InputError(source, "", "truncated or damaged checkpoint; cannot resume");
  };
  auto get_int = [&] {
    std::int32_t v = 0;
    if (bytes.size() - at < sizeof v) throw truncated();
    std::memcpy(&v, bytes.data() + at, sizeof v);
    at += sizeof v;
    return v;
  };
  auto get_doubles = [&](double* data, std::int64_t n) {
    if (static_cast<std::uint64_t>(bytes.size() - at) / sizeof(double) <
        static_cast<std::uint64_t>(n))
      throw truncated();
    std::memcpy(data, bytes.data() + at, sizeof(double) * n);
    at += sizeof(double) * n;
  };
  SceneCheckpoint c;
  c.frame = get_int();
  const std::int32_t people = get_int();
  if (people <= 0) throw truncated();
  for (std::int32_t k = 0; k < people; ++k) {
    const std::int32_t name = get_int();
    if (name < 0 || bytes.size() - at < static_cast<size_t>(name)) throw truncated();
    c.subjects.push_back(bytes.substr(at, name));
    at += name;
    const std::int64_t dim = get_int(), n = get_int();
    if (dim <= 0 || n <= 0 || dim * n > static_cast<std::int64_t>(bytes.size())) throw truncated();
    Checkpoint p;
    p.frame = c.frame;
    p.states.resize(dim, n);
    p.weights.resize(n);
    p.errors.resize(n);
    get_doubles(p.states.data(), dim * n);
    get_doubles(p.weights.data(), n);
    get_doubles(p.errors.data(), n);
    c.people.push_back(std::move(p));
  }
  if (at != bytes.size()) throw truncated();
  return c;
}

void WriteSceneCheckpoint(const std::filesystem::path& path, const SceneCheckpoint& checkpoint) {
  WriteFileAtomically(path, EncodeSceneCheckpoint(checkpoint));
}

SceneCheckpoint ReadSceneCheckpoint(const std::filesystem::path& path) {
  return DecodeSceneCheckpoint(ReadWholeFile(path), path.string());
}

std::string FrameStatsHeader(bool motion_case) {
  return std::string(kStatsHeader) + (motion_case ? ",motion_case" : "");
}

std::string FormatFrameStats(const FrameStats& s) {
  char row[256];
  std::snprintf(row, sizeof row, "%d,%lld,%.4f,%.4f,%.1f,%d,%d,%.1f,%d\n", s.frame,
                static_cast<long long>(s.evaluations), s.seconds, s.survival, s.best_error,
                s.layers, s.restarts, s.estimate_error, s.retried ? 1 : 0);
  if (s.motion_case.empty()) return row;
  std::string out = row;
  out.back() = ',';
  return out + s.motion_case + "\n";
}

FrameStatsWriter::FrameStatsWriter(const std::filesystem::path& path, bool append, bool motion_case)
    : path_(path), out_(path, append ? std::ios::app : std::ios::trunc) {
  if (!out_) throw InputError(path.string(), "", "cannot be opened for writing");
  if (!append) {
    out_ << FrameStatsHeader(motion_case) << "\n";
    out_.flush();
  }
}

void FrameStatsWriter::Write(const FrameStats& stats) {
  out_ << FormatFrameStats(stats);
  out_.flush();
  if (!out_) throw InputError(path_.string(), "", "cannot be written (disk full?)");
}

std::vector<FrameStats> ReadFrameStats(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), "", "cannot be read");
  std::string line;
  if (!std::getline(in, line) || (line != FrameStatsHeader() && line != FrameStatsHeader(true)))
    throw InputError(path.string(), "line 1", "expected the header '" + FrameStatsHeader() + "'");
  const bool with_case = line == FrameStatsHeader(true);
  const int fields = CountFields(line);
  std::vector<FrameStats> rows;
  for (int number = 2; std::getline(in, line); ++number) {
    const std::string where = "line " + std::to_string(number);
    if (CountFields(line) != fields)
      throw InputError(path.string(), where,
                       "expected " + std::to_string(fields) + " comma-separated fields");
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string item; std::getline(ss, item, ',');) f.push_back(item);
    if (static_cast<int>(f.size()) < fields) f.resize(fields);  // an empty last field
    auto number_of = [&](int i, auto& value) {
      const char* b = f[i].data();
      const char* e = b + f[i].size();
      const auto [end, ec] = std::from_chars(b, e, value);
      if (ec != std::errc() || end != e || b == e)
        throw InputError(path.string(), where,
                         "field " + std::to_string(i + 1) + " '" + f[i] + "' is not a number");
    };
    FrameStats s;
    int retried = 0;
    long long evaluations = 0;
    number_of(0, s.frame);
    number_of(1, evaluations);
    number_of(2, s.seconds);
    number_of(3, s.survival);
    number_of(4, s.best_error);
    number_of(5, s.layers);
    number_of(6, s.restarts);
    number_of(7, s.estimate_error);
    number_of(8, retried);
    s.evaluations = evaluations;
    s.retried = retried != 0;
    if (with_case) s.motion_case = f[9];
    rows.push_back(std::move(s));
  }
  return rows;
}

void TruncateFrameCsv(const std::filesystem::path& path, int last_frame, bool backward) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), "", "missing; cannot resume");
  std::string line, kept;
  int fields = -1;
  while (std::getline(in, line)) {
    if (fields < 0) {  // the header
      fields = CountFields(line);
      kept += line + "\n";
      continue;
    }
    int frame = 0;
    const auto [end, ec] = std::from_chars(line.data(), line.data() + line.size(), frame);
    const bool whole_row =
        ec == std::errc() && end != line.data() && *end == ',' && CountFields(line) == fields;
    if (whole_row && (backward ? frame >= last_frame : frame <= last_frame)) kept += line + "\n";
  }
  in.close();
  WriteFileAtomically(path, kept);
}

}  // namespace umbra::io
