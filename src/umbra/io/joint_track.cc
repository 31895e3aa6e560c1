#include "umbra/io/joint_track.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "umbra/body/skeleton.h"
#include "umbra/util/atomic_file.h"
#include "umbra/util/error.h"

namespace umbra::io {
namespace {

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::stringstream ss(line);
  while (std::getline(ss, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

std::string Header(const std::vector<std::string>& names) {
  std::string h = "frame,time_s";
  for (const auto& n : names) h += "," + n + "_x," + n + "_y," + n + "_z";
  return h;
}

std::string Row(int frame, double time, const Eigen::Matrix3Xd& p) {
  std::string row = std::to_string(frame);
  char buf[64];
  std::snprintf(buf, sizeof buf, ",%.6f", time);
  row += buf;
  for (int j = 0; j < p.cols(); ++j)
    for (int a = 0; a < 3; ++a) {
      std::snprintf(buf, sizeof buf, ",%.2f", p(a, j));
      row += buf;
    }
  return row;
}

double ParseNumber(const std::string& cell, const std::string& file, int line, int column) {
  const char* begin = cell.data();
  const char* end = begin + cell.size();
  while (begin < end && *begin == ' ') ++begin;
  while (end > begin && (end[-1] == ' ' || end[-1] == '\r')) --end;
  double value = 0;
  auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end || begin == end)
    throw InputError(
        file, "line " + std::to_string(line),
        "column " + std::to_string(column + 1) + " is '" + cell + "', expected a number");
  // Positions are mm and times seconds: a NaN, an infinity or 1e300 is a broken file, not a
  // joint position (it would turn every error computed from it into NaN).
  if (!std::isfinite(value) || std::abs(value) > 1e9)
    throw InputError(file, "line " + std::to_string(line),
                     "column " + std::to_string(column + 1) + " is '" + cell +
                         "', expected a finite number within +-1e9");
  return value;
}

}  // namespace

int JointTrack::Find(const std::string& name) const {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  return -1;
}

void JointTrack::AddFrame(int frame, double time, const Eigen::Matrix3Xd& points) {
  frames.push_back(frame);
  times.push_back(time);
  positions.push_back(points);
}

std::vector<std::string> UmbraJointNames() {
  std::vector<std::string> names;
  for (int i = 0; i < body::kNumJointPoints; ++i) names.emplace_back(body::JointPointName(i));
  return names;
}

JointTrack ReadJointTrack(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path);
  if (!in) throw InputError(file, "", "cannot open the joint CSV file");
  std::string line;
  if (!std::getline(in, line)) throw InputError(file, "line 1", "empty file, expected a header");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const auto header = SplitCsv(line);
  if (header.size() < 2 || header[0] != "frame" || header[1] != "time_s")
    throw InputError(file, "line 1", "header must start with 'frame,time_s'");
  if ((header.size() - 2) % 3 != 0)
    throw InputError(
        file, "line 1",
        "expected 3 columns (<NAME>_x,<NAME>_y,<NAME>_z) per point after time_s, found " +
            std::to_string(header.size() - 2));
  JointTrack track;
  for (size_t c = 2; c < header.size(); c += 3) {
    const std::string& x = header[c];
    if (x.size() < 3 || x.substr(x.size() - 2) != "_x")
      throw InputError(file, "line 1",
                       "column " + std::to_string(c + 1) + " is '" + x + "', expected <NAME>_x");
    const std::string name = x.substr(0, x.size() - 2);
    if (header[c + 1] != name + "_y" || header[c + 2] != name + "_z")
      throw InputError(file, "line 1",
                       "columns after '" + x + "' must be " + name + "_y," + name + "_z");
    track.names.push_back(name);
  }
  const size_t n = track.names.size();
  int line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const auto cells = SplitCsv(line);
    if (cells.size() != header.size())
      throw InputError(file, "line " + std::to_string(line_number),
                       "expected " + std::to_string(header.size()) + " values, found " +
                           std::to_string(cells.size()));
    Eigen::Matrix3Xd p(3, n);
    for (size_t j = 0; j < n; ++j)
      for (int a = 0; a < 3; ++a)
        p(a, j) = ParseNumber(cells[2 + 3 * j + a], file, line_number, 2 + 3 * j + a);
    const double frame = ParseNumber(cells[0], file, line_number, 0);
    if (frame != std::floor(frame) || frame < 0)
      throw InputError(file, "line " + std::to_string(line_number),
                       "frame '" + cells[0] + "' is not a whole number >= 0");
    if (!track.frames.empty() && frame <= track.frames.back())
      throw InputError(file, "line " + std::to_string(line_number),
                       "frame " + cells[0] + (frame == track.frames.back() ? " is repeated" : "") +
                           "; expected frame numbers that increase from row to row (after " +
                           std::to_string(track.frames.back()) + ")");
    track.AddFrame(static_cast<int>(frame), ParseNumber(cells[1], file, line_number, 1), p);
  }
  return track;
}

void WriteJointTrack(const std::filesystem::path& path, const JointTrack& track) {
  // The same bytes as JointTrackWriter's, but written whole and atomically.
  std::string text = Header(track.names) + '\n';
  for (int f = 0; f < track.num_frames(); ++f) {
    UMBRA_CHECK(track.positions[f].cols() == static_cast<long>(track.names.size()),
                "joint count mismatch");
    text += Row(track.frames[f], track.times[f], track.positions[f]) + '\n';
  }
  WriteFileAtomically(path, text);
}

JointTrackWriter::JointTrackWriter(const std::filesystem::path& path,
                                   std::vector<std::string> names, bool append)
    : path_(path), names_(std::move(names)) {
  if (append && std::filesystem::exists(path)) {
    std::ifstream in(path);
    std::string first;
    std::getline(in, first);
    if (first != Header(names_))
      throw InputError(path.string(), "line 1", "cannot append: the header does not match");
    out_.open(path, std::ios::app);
  } else {
    out_.open(path, std::ios::trunc);
    out_ << Header(names_) << '\n';
  }
  if (!out_) throw InputError(path.string(), "", "cannot open for writing");
  out_.flush();
}

void JointTrackWriter::Write(int frame, double time, const Eigen::Matrix3Xd& points) {
  UMBRA_CHECK(points.cols() == static_cast<long>(names_.size()), "joint count mismatch");
  out_ << Row(frame, time, points) << '\n';
  out_.flush();
  if (!out_) throw InputError(path_.string(), "", "write failed (disk full?)");
}

}  // namespace umbra::io
