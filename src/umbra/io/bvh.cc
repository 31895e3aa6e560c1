#include "umbra/io/bvh.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "umbra/util/atomic_file.h"
#include "umbra/util/error.h"

namespace umbra::io {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;
// Deeper nesting than this is certainly not a skeleton; refusing it keeps the recursive parser
// from overflowing the stack on hostile input.
constexpr int kMaxDepth = 1000;

constexpr std::array<std::string_view, 6> kChannelNames = {"Xposition", "Yposition", "Zposition",
                                                           "Xrotation", "Yrotation", "Zrotation"};

bool IEquals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    char x = a[i], y = b[i];
    if (x >= 'A' && x <= 'Z') x = static_cast<char>(x - 'A' + 'a');
    if (y >= 'A' && y <= 'Z') y = static_cast<char>(y - 'A' + 'a');
    if (x != y) return false;
  }
  return true;
}

bool IsSpace(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}
bool IsInlineSpace(char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f'; }

std::string Quote(std::string_view token) {
  if (token.empty()) return "end of file";
  // Long garbage (a binary file, say) would flood the message.
  if (token.size() > 40) return "'" + std::string(token.substr(0, 40)) + "...'";
  return "'" + std::string(token) + "'";
}

// For a value expected on the same line: an empty token means the line ended.
std::string Found(std::string_view token) { return token.empty() ? "nothing" : Quote(token); }

// Largest magnitude of an OFFSET or channel value: 10 km in millimetres, or ~28,000 turns.
// Beyond it the forward kinematics lose all precision or overflow to inf/NaN.
constexpr double kMaxBvhValue = 1e7;

// Parses a whole token as a finite double; false if it is not one.
bool ParseDouble(std::string_view token, double* out) {
  const char* first = token.data();
  const char* last = first + token.size();
  if (first != last && *first == '+') ++first;  // from_chars rejects a leading '+'
  auto [ptr, ec] = std::from_chars(first, last, *out);
  return ec == std::errc() && ptr == last && first != last && std::isfinite(*out);
}

bool ParseInt(std::string_view token, long long* out) {
  const char* first = token.data();
  const char* last = first + token.size();
  if (first != last && *first == '+') ++first;
  auto [ptr, ec] = std::from_chars(first, last, *out);
  return ec == std::errc() && ptr == last && first != last;
}

// A streaming tokenizer over the file text that tracks line numbers (CRLF, LF or CR end a line).
class Lexer {
 public:
  Lexer(std::string_view text, const std::string& source)
      : p_(text.data()), end_(text.data() + text.size()), source_(source) {
    if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") p_ += 3;  // UTF-8 BOM
  }

  int line() const { return line_; }
  bool AtEnd() const { return p_ == end_; }
  bool AtLineEnd() const { return p_ == end_ || *p_ == '\n' || *p_ == '\r'; }

  void ConsumeLineEnd() {
    if (p_ == end_) return;
    if (*p_ == '\r') {
      ++p_;
      if (p_ != end_ && *p_ == '\n') ++p_;
      ++line_;
    } else if (*p_ == '\n') {
      ++p_;
      ++line_;
    }
  }

  void SkipSpace() {
    while (p_ != end_ && IsSpace(*p_)) {
      if (*p_ == '\n' || *p_ == '\r') {
        ConsumeLineEnd();
      } else {
        ++p_;
      }
    }
  }

  void SkipInlineSpace() {
    while (p_ != end_ && IsInlineSpace(*p_)) ++p_;
  }

  // The next whitespace-delimited token, possibly on a later line; empty at end of file.
  // token_line() is its line.
  std::string_view Next() {
    SkipSpace();
    token_line_ = line_;
    return InlineToken();
  }

  // The next token on the current line only; empty if the line has no more. Braces are tokens
  // of their own even when glued to something ("}}", "{OFFSET").
  std::string_view InlineToken() {
    SkipInlineSpace();
    const char* start = p_;
    if (p_ != end_ && (*p_ == '{' || *p_ == '}')) {
      ++p_;
    } else {
      while (p_ != end_ && !IsSpace(*p_) && *p_ != '{' && *p_ != '}') ++p_;
    }
    return std::string_view(start, p_ - start);
  }

  // The rest of the current line with surrounding whitespace removed; the line end is left.
  std::string_view RestOfLine() {
    SkipInlineSpace();
    const char* start = p_;
    while (p_ != end_ && *p_ != '\n' && *p_ != '\r') ++p_;
    const char* stop = p_;
    while (stop > start && IsInlineSpace(stop[-1])) --stop;
    return std::string_view(start, stop - start);
  }

  int token_line() const { return token_line_; }

  // Parses the next token as a finite number; `what` says what it is for the message.
  double NextNumber(const std::string& what) {
    const std::string_view token = Next();
    double value = 0.0;
    if (!ParseDouble(token, &value)) {
      Fail(token_line_, "expected a number (" + what + "), found " + Quote(token));
    }
    if (std::abs(value) > kMaxBvhValue)
      Fail(token_line_, "expected " + what + " within +-1e7, found " + Quote(token));
    return value;
  }

  [[noreturn]] void Fail(int line, const std::string& what) const {
    throw InputError(source_, "line " + std::to_string(line), what);
  }

  size_t remaining() const { return static_cast<size_t>(end_ - p_); }

 private:
  const char* p_;
  const char* end_;
  const std::string& source_;
  int line_ = 1;
  int token_line_ = 1;
};

class Parser {
 public:
  Parser(std::string_view text, const std::string& source) : lex_(text, source) {}

  BvhMotion Parse() {
    std::string_view token = lex_.Next();
    if (!IEquals(token, "HIERARCHY")) {
      lex_.Fail(lex_.token_line(),
                "expected 'HIERARCHY' at the start of a BVH file, found " + Quote(token));
    }
    while (true) {
      token = lex_.Next();
      if (IEquals(token, "ROOT")) {
        ParseJoint(-1, /*is_end_site=*/false, lex_.token_line(), 0);
      } else if (IEquals(token, "MOTION") && !motion_.joints.empty()) {
        break;
      } else if (motion_.joints.empty()) {
        lex_.Fail(lex_.token_line(), "expected 'ROOT' after HIERARCHY, found " + Quote(token));
      } else if (token == "}") {
        lex_.Fail(lex_.token_line(),
                  "unbalanced braces: '}' without a matching '{' (expected 'ROOT' or 'MOTION')");
      } else {
        lex_.Fail(lex_.token_line(),
                  "expected 'ROOT' or 'MOTION' after the hierarchy, found " + Quote(token));
      }
    }
    NameEndSites();
    ParseMotion();
    return std::move(motion_);
  }

 private:
  // Parses a ROOT/JOINT (name follows on the line) or End Site block whose keyword was on
  // `keyword_line`.
  void ParseJoint(int parent, bool is_end_site, int keyword_line, int depth) {
    if (depth > kMaxDepth) lex_.Fail(keyword_line, "expected at most 1000 nested joints");
    BvhJoint joint;
    joint.parent = parent;
    joint.is_end_site = is_end_site;
    bool brace_on_line = false;
    if (!is_end_site) {
      std::string_view name = lex_.RestOfLine();
      // Tolerate "JOINT name {" on one line.
      if (!name.empty() && name.back() == '{') {
        brace_on_line = true;
        name.remove_suffix(1);
        while (!name.empty() && IsInlineSpace(name.back())) name.remove_suffix(1);
      }
      if (name.empty()) lex_.Fail(keyword_line, "expected a joint name after ROOT/JOINT");
      joint.name = std::string(name);
      auto [it, inserted] = name_lines_.emplace(joint.name, keyword_line);
      if (!inserted) {
        lex_.Fail(keyword_line, "duplicate joint name '" + joint.name + "' (first on line " +
                                    std::to_string(it->second) + ")");
      }
    } else {
      std::string_view rest = lex_.RestOfLine();
      if (rest == "{") {
        brace_on_line = true;
      } else if (!rest.empty()) {
        lex_.Fail(keyword_line, "expected '{' after 'End Site', found " + Quote(rest));
      }
    }
    const std::string label = is_end_site ? "the End Site of '" + motion_.joints[parent].name + "'"
                                          : "joint '" + joint.name + "'";
    const int index = static_cast<int>(motion_.joints.size());
    motion_.joints.push_back(std::move(joint));

    if (!brace_on_line) {
      const std::string_view token = lex_.Next();
      if (token != "{") {
        lex_.Fail(lex_.token_line(), "expected '{' to open " + label + ", found " + Quote(token));
      }
    }
    const int open_line = lex_.line();
    bool has_offset = false;
    bool has_channels = false;
    while (true) {
      const std::string_view token = lex_.Next();
      const int line = lex_.token_line();
      if (IEquals(token, "OFFSET")) {
        if (has_offset) lex_.Fail(line, "expected one OFFSET in " + label + ", found a second");
        has_offset = true;
        Eigen::Vector3d offset;
        for (int k = 0; k < 3; ++k) {
          offset[k] =
              lex_.NextNumber("OFFSET component " + std::to_string(k + 1) + " of 3 of " + label);
        }
        motion_.joints[index].offset = offset;
      } else if (IEquals(token, "CHANNELS")) {
        if (is_end_site) lex_.Fail(line, "expected no CHANNELS in " + label);
        if (has_channels) lex_.Fail(line, "expected one CHANNELS line in " + label);
        has_channels = true;
        ParseChannels(index, label);
      } else if (IEquals(token, "JOINT")) {
        if (is_end_site) lex_.Fail(line, "expected no JOINT inside " + label);
        ParseJoint(index, false, line, depth + 1);
      } else if (IEquals(token, "End")) {
        if (is_end_site) lex_.Fail(line, "expected no End Site inside " + label);
        const std::string_view site = lex_.InlineToken();
        if (!IEquals(site, "Site")) {
          lex_.Fail(line, "expected 'End Site', found 'End " + std::string(site) + "'");
        }
        ParseJoint(index, true, line, depth + 1);
      } else if (token == "}") {
        if (!has_offset) lex_.Fail(line, "expected an OFFSET in " + label + " before '}'");
        return;
      } else if (token.empty() || IEquals(token, "MOTION") || IEquals(token, "ROOT")) {
        lex_.Fail(line, "unbalanced braces: expected '}' closing " + label + " (opened on line " +
                            std::to_string(open_line) + "), found " + Quote(token));
      } else {
        lex_.Fail(line, "expected OFFSET, CHANNELS, JOINT, End Site or '}' in " + label +
                            ", found " + Quote(token));
      }
    }
  }

  void ParseChannels(int index, const std::string& label) {
    const std::string_view count_token = lex_.Next();
    long long count = 0;
    if (!ParseInt(count_token, &count) || count < 0 || count > 6) {
      lex_.Fail(lex_.token_line(), "expected a channel count from 0 to 6 after CHANNELS in " +
                                       label + ", found " + Quote(count_token));
    }
    std::vector<BvhChannel>& channels = motion_.joints[index].channels;
    for (int k = 0; k < count; ++k) {
      const std::string_view token = lex_.Next();
      int c = 0;
      while (c < 6 && !IEquals(token, kChannelNames[c])) ++c;
      if (c == 6) {
        lex_.Fail(lex_.token_line(),
                  "expected a channel name (Xposition, Yposition, Zposition, Xrotation, "
                  "Yrotation or Zrotation) for channel " +
                      std::to_string(k + 1) + " of " + std::to_string(count) + " of " + label +
                      ", found " + Quote(token));
      }
      const BvhChannel channel = static_cast<BvhChannel>(c);
      if (std::find(channels.begin(), channels.end(), channel) != channels.end()) {
        lex_.Fail(lex_.token_line(),
                  "expected each channel once in " + label + ", found " + Quote(token) + " twice");
      }
      channels.push_back(channel);
    }
  }

  // "<parent>End", made unique against every other name.
  void NameEndSites() {
    std::unordered_set<std::string> used;
    for (const BvhJoint& j : motion_.joints) {
      if (!j.is_end_site) used.insert(j.name);
    }
    for (BvhJoint& j : motion_.joints) {
      if (!j.is_end_site) continue;
      const std::string base = motion_.joints[j.parent].name + "End";
      std::string name = base;
      for (int k = 2; used.count(name); ++k) name = base + "_" + std::to_string(k);
      used.insert(name);
      j.name = std::move(name);
    }
  }

  // The keyword `key` ("Frames:" or "Time:"), possibly glued to its value ("Frames:12").
  // Returns the value token.
  std::string_view KeywordValue(std::string_view key, const std::string& expected) {
    std::string_view token = lex_.Next();
    if (token.size() >= key.size() && IEquals(token.substr(0, key.size()), key)) {
      token.remove_prefix(key.size());
      if (!token.empty()) return token;
      return lex_.InlineToken();
    }
    lex_.Fail(lex_.token_line(), "expected " + expected + ", found " + Quote(token));
  }

  void ParseMotion() {
    std::string_view token = KeywordValue("Frames:", "'Frames: <count>' after MOTION");
    const int frames_line = lex_.token_line();
    long long n = 0;
    if (!ParseInt(token, &n) || n < 0 || n > 100'000'000) {
      lex_.Fail(frames_line,
                "expected a non-negative frame count after 'Frames:', found " + Found(token));
    }
    token = lex_.Next();
    if (!IEquals(token, "Frame")) {
      lex_.Fail(lex_.token_line(),
                "expected 'Frame Time: <seconds>' after 'Frames:', found " + Quote(token));
    }
    const int time_line = lex_.token_line();
    token = KeywordValue("Time:", "'Frame Time: <seconds>'");
    double frame_time = 0.0;
    if (!ParseDouble(token, &frame_time) || frame_time <= 0.0) {
      lex_.Fail(time_line, "expected a positive frame time in seconds after 'Frame Time:', found " +
                               Found(token));
    }
    motion_.frame_time = frame_time;
    token = lex_.InlineToken();
    if (!token.empty()) {
      lex_.Fail(time_line,
                "expected the end of the line after the frame time, found " + Quote(token));
    }
    lex_.ConsumeLineEnd();

    const int cols = motion_.ChannelCount();
    // Row by row as they arrive; the reservation is capped by the text size (every value takes
    // at least two characters) so a bogus huge 'Frames:' cannot exhaust memory before the
    // truncation is noticed.
    std::vector<double> values;
    values.reserve(static_cast<size_t>(std::min<long long>(n * cols, lex_.remaining() / 2 + 1)));
    for (long long f = 0; f < n && cols > 0; ++f) {
      // Blank lines between frames are tolerated.
      while (true) {
        lex_.SkipInlineSpace();
        if (lex_.AtEnd() || !lex_.AtLineEnd()) break;
        lex_.ConsumeLineEnd();
      }
      if (lex_.AtEnd()) {
        lex_.Fail(lex_.line(), "file truncated: expected " + std::to_string(n) +
                                   " frame lines ('Frames:' on line " +
                                   std::to_string(frames_line) + "), found " + std::to_string(f) +
                                   " before the end of the file");
      }
      const int line = lex_.line();
      int count = 0;
      while (true) {
        const std::string_view value = lex_.InlineToken();
        if (value.empty()) break;
        double v = 0.0;
        if (count < cols && !ParseDouble(value, &v)) {
          lex_.Fail(line, "expected a number for " + DescribeColumn(count) + " in frame " +
                              std::to_string(f + 1) + ", found " + Quote(value));
        }
        if (count < cols && std::abs(v) > kMaxBvhValue) {
          lex_.Fail(line, "expected " + DescribeColumn(count) + " in frame " +
                              std::to_string(f + 1) + " within +-1e7, found " + Quote(value));
        }
        if (count < cols) values.push_back(v);
        ++count;
      }
      if (count != cols) {
        lex_.Fail(line, "expected " + std::to_string(cols) + " values (one per channel) in frame " +
                            std::to_string(f + 1) + ", found " + std::to_string(count));
      }
      lex_.ConsumeLineEnd();
    }
    const std::string_view extra = lex_.Next();
    if (!extra.empty()) {
      lex_.Fail(lex_.token_line(), "expected the end of the file after the " + std::to_string(n) +
                                       " frames declared by 'Frames:' (line " +
                                       std::to_string(frames_line) + "), found " + Quote(extra));
    }
    motion_.frames.resize(n, cols);
    if (cols > 0) {
      motion_.frames =
          Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
              values.data(), n, cols);
    }
  }

  // "value 5 (joint 'lfemur' Zrotation)" for column `col`.
  std::string DescribeColumn(int col) const {
    int base = 0;
    for (const BvhJoint& j : motion_.joints) {
      const int n = static_cast<int>(j.channels.size());
      if (col < base + n) {
        return "value " + std::to_string(col + 1) + " (joint '" + j.name + "' " +
               std::string(BvhChannelName(j.channels[col - base])) + ")";
      }
      base += n;
    }
    return "value " + std::to_string(col + 1);
  }

  Lexer lex_;
  BvhMotion motion_;
  std::unordered_map<std::string, int> name_lines_;
};

// Rotation about axis 0/1/2 by `rad`.
Eigen::Matrix3d AxisRotation(int axis, double rad) {
  return Eigen::AngleAxisd(rad, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}

double WrapNear(double angle, double ref) { return ref + std::remainder(angle - ref, 2.0 * kPi); }

// Angles (a, b, c), radians, with R = R_i(a) * R_j(b) * R_k(c) for distinct axes (i, j, k):
// of the two Tait-Bryan solutions (and their 2 pi multiples) the one nearest `ref`. At gimbal
// lock (b = +-90 deg) only a -+ c is determined; c is then taken from `ref`.
Eigen::Vector3d MatrixToEulerNear(const Eigen::Matrix3d& r, int i, int j, int k,
                                  const Eigen::Vector3d& ref) {
  const double sign = (j == (i + 1) % 3) ? 1.0 : -1.0;  // even permutation of (x, y, z)?
  const double cb = std::hypot(r(i, i), r(i, j));
  const double b = std::atan2(sign * r(i, k), cb);
  if (cb < 1e-9) {
    const double c = ref[2];
    const Eigen::Matrix3d rp = r * AxisRotation(k, -c);  // = R_i(a) * R_j(b)
    const double a = std::atan2(sign * rp(k, j), rp(j, j));
    return Eigen::Vector3d(WrapNear(a, ref[0]), WrapNear(b, ref[1]), c);
  }
  const double a = std::atan2(-sign * r(j, k), r(k, k));
  const double c = std::atan2(-sign * r(i, j), r(i, i));
  const Eigen::Vector3d s1(WrapNear(a, ref[0]), WrapNear(b, ref[1]), WrapNear(c, ref[2]));
  const Eigen::Vector3d s2(WrapNear(a + kPi, ref[0]), WrapNear(kPi - b, ref[1]),
                           WrapNear(c + kPi, ref[2]));
  return (s1 - ref).cwiseAbs().sum() <= (s2 - ref).cwiseAbs().sum() ? s1 : s2;
}

void AppendNumber(std::string* out, double v) {
  char buf[32];
  // Shortest representation that reads back to the same double.
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  UMBRA_CHECK(ec == std::errc(), "to_chars failed");
  out->append(buf, ptr);
}

void CheckWellFormed(const BvhMotion& m) {
  const int n = static_cast<int>(m.joints.size());
  for (int j = 0; j < n; ++j) {
    const BvhJoint& joint = m.joints[j];
    UMBRA_CHECK(joint.parent >= -1 && joint.parent < j,
                "BVH joint '" + joint.name + "': parent must precede the joint");
    UMBRA_CHECK(!joint.is_end_site || joint.channels.empty(),
                "BVH end site '" + joint.name + "' has channels");
    UMBRA_CHECK(joint.parent < 0 || !m.joints[joint.parent].is_end_site,
                "BVH joint '" + joint.name + "' is the child of an end site");
    UMBRA_CHECK(joint.channels.size() <= 6, "BVH joint '" + joint.name + "' has > 6 channels");
  }
  UMBRA_CHECK(m.frames.cols() == m.ChannelCount(), "BVH frames.cols() != ChannelCount()");
}

}  // namespace

std::string_view BvhChannelName(BvhChannel c) { return kChannelNames[static_cast<int>(c)]; }

int BvhMotion::FindJoint(std::string_view name) const {
  for (size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

int BvhMotion::ChannelCount() const {
  int n = 0;
  for (const BvhJoint& j : joints) n += static_cast<int>(j.channels.size());
  return n;
}

std::vector<int> BvhMotion::ChannelOffsets() const {
  std::vector<int> offsets(joints.size());
  int n = 0;
  for (size_t i = 0; i < joints.size(); ++i) {
    offsets[i] = n;
    n += static_cast<int>(joints[i].channels.size());
  }
  return offsets;
}

double BvhMotion::fps() const {
  const double rate = 1.0 / frame_time;
  const double nearest = std::round(rate);
  if (nearest >= 1.0 && std::abs(rate - nearest) <= 1e-4 * nearest) return nearest;
  return rate;
}

BvhMotion ParseBvh(std::string_view text, const std::string& source) {
  return Parser(text, source).Parse();
}

BvhMotion ReadBvh(const std::filesystem::path& path) {
  const std::string source = path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw InputError(source, "",
                     std::filesystem::exists(path, ec) ? "expected a BVH file, found a directory "
                                                         "or special file"
                                                       : "BVH file not found");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(source, "", "cannot open BVH file for reading");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(source, "", "error while reading BVH file");
  return ParseBvh(text, source);
}

void WriteBvh(const std::filesystem::path& path, const BvhMotion& motion) {
  CheckWellFormed(motion);
  const int n = static_cast<int>(motion.joints.size());
  std::vector<std::vector<int>> children(n);
  std::vector<int> roots;
  for (int j = 0; j < n; ++j) {
    const BvhJoint& joint = motion.joints[j];
    UMBRA_CHECK(joint.is_end_site ||
                    (!joint.name.empty() && joint.name.find_first_of("\r\n") == std::string::npos &&
                     !IsSpace(joint.name.front()) && !IsSpace(joint.name.back())),
                "BVH joint name '" + joint.name + "' cannot be written");
    (joint.parent < 0 ? roots : children[joint.parent]).push_back(j);
  }
  for (int r : roots) UMBRA_CHECK(!motion.joints[r].is_end_site, "BVH root is an end site");

  std::string out;
  out.reserve(256 * n + 16 * motion.frames.size());
  out += "HIERARCHY\n";
  std::vector<int> order;  // depth-first, the column order of the file
  order.reserve(n);
  // Iterative depth-first walk; the closing brace is emitted when a joint is popped the
  // second time.
  std::vector<std::pair<int, bool>> stack;
  for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.emplace_back(*it, false);
  std::vector<int> depth(n, 0);
  while (!stack.empty()) {
    auto [j, closing] = stack.back();
    stack.pop_back();
    const BvhJoint& joint = motion.joints[j];
    const std::string indent(depth[j], '\t');
    if (closing) {
      out += indent + "}\n";
      continue;
    }
    order.push_back(j);
    if (joint.is_end_site) {
      out += indent + "End Site\n";
    } else {
      out += indent + (joint.parent < 0 ? "ROOT " : "JOINT ") + joint.name + "\n";
    }
    out += indent + "{\n" + indent + "\tOFFSET";
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      AppendNumber(&out, joint.offset[k]);
    }
    out += '\n';
    if (!joint.is_end_site) {
      out += indent + "\tCHANNELS " + std::to_string(joint.channels.size());
      for (BvhChannel c : joint.channels) {
        out += ' ';
        out += BvhChannelName(c);
      }
      out += '\n';
    }
    stack.emplace_back(j, true);
    for (auto it = children[j].rbegin(); it != children[j].rend(); ++it) {
      depth[*it] = depth[j] + 1;
      stack.emplace_back(*it, false);
    }
  }
  out += "MOTION\nFrames: " + std::to_string(motion.frames.rows()) + "\nFrame Time: ";
  AppendNumber(&out, motion.frame_time);
  out += '\n';

  const std::vector<int> offsets = motion.ChannelOffsets();
  std::vector<int> columns;  // file column -> motion column
  columns.reserve(motion.frames.cols());
  for (int j : order) {
    for (size_t k = 0; k < motion.joints[j].channels.size(); ++k) {
      columns.push_back(offsets[j] + static_cast<int>(k));
    }
  }
  for (Eigen::Index f = 0; f < motion.frames.rows(); ++f) {
    for (size_t c = 0; c < columns.size(); ++c) {
      if (c > 0) out += ' ';
      AppendNumber(&out, motion.frames(f, columns[c]));
    }
    out += '\n';
  }

  WriteFileAtomically(path, out);
}

std::vector<Eigen::Isometry3d> BvhGlobalTransforms(const BvhMotion& motion, int frame) {
  UMBRA_CHECK(frame >= 0 && frame < motion.frames.rows(), "BVH frame index out of range");
  UMBRA_CHECK(motion.frames.cols() == motion.ChannelCount(), "BVH frames.cols() != channels");
  const int n = static_cast<int>(motion.joints.size());
  std::vector<Eigen::Isometry3d> global(n);
  int col = 0;
  for (int j = 0; j < n; ++j) {
    const BvhJoint& joint = motion.joints[j];
    Eigen::Vector3d t = joint.offset;
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    for (BvhChannel c : joint.channels) {
      const double v = motion.frames(frame, col++);
      if (IsRotation(c)) {
        r = r * AxisRotation(ChannelAxis(c), v * kDegToRad);
      } else {
        t[ChannelAxis(c)] += v;
      }
    }
    Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
    local.linear() = r;
    local.translation() = t;
    if (joint.parent < 0) {
      global[j] = local;
    } else {
      UMBRA_CHECK(joint.parent < j, "BVH parent must precede its child");
      global[j] = global[joint.parent] * local;
    }
  }
  return global;
}

std::vector<Eigen::Vector3d> BvhWorldPositions(const BvhMotion& motion, int frame) {
  const std::vector<Eigen::Isometry3d> global = BvhGlobalTransforms(motion, frame);
  std::vector<Eigen::Vector3d> positions(global.size());
  for (size_t j = 0; j < global.size(); ++j) positions[j] = global[j].translation();
  return positions;
}

BvhMotion Resample(const BvhMotion& motion, double target_fps) {
  if (!std::isfinite(target_fps) || target_fps <= 0.0) {
    std::ostringstream value;
    value << target_fps;
    throw InputError("target_fps", "", "expected a positive frame rate, got " + value.str());
  }
  UMBRA_CHECK(motion.frames.cols() == motion.ChannelCount(), "BVH frames.cols() != channels");
  BvhMotion out;
  out.joints = motion.joints;
  out.frame_time = 1.0 / target_fps;
  const Eigen::Index n = motion.frames.rows();
  if (n == 0) {
    out.frames.resize(0, motion.frames.cols());
    return out;
  }
  const double src_fps = motion.fps();
  // The epsilons absorb rounding where a sample falls exactly on a source frame.
  constexpr double kEps = 1e-9;
  const Eigen::Index m =
      static_cast<Eigen::Index>(std::floor((n - 1) * target_fps / src_fps + kEps)) + 1;
  out.frames.resize(m, motion.frames.cols());

  // Joints whose three rotation channels get slerped: the columns of those channels.
  struct SlerpJoint {
    std::array<int, 3> cols;
    std::array<int, 3> axes;
  };
  std::vector<SlerpJoint> slerp_joints;
  std::vector<bool> slerped(motion.frames.cols(), false);
  const std::vector<int> offsets = motion.ChannelOffsets();
  for (size_t j = 0; j < motion.joints.size(); ++j) {
    SlerpJoint s;
    int count = 0;
    const auto& channels = motion.joints[j].channels;
    for (size_t k = 0; k < channels.size(); ++k) {
      if (!IsRotation(channels[k])) continue;
      if (count < 3) {
        s.cols[count] = offsets[j] + static_cast<int>(k);
        s.axes[count] = ChannelAxis(channels[k]);
      }
      ++count;
    }
    // The reader forbids repeated channels, but a motion built in code might have them.
    if (count == 3 && s.axes[0] != s.axes[1] && s.axes[1] != s.axes[2] && s.axes[0] != s.axes[2]) {
      slerp_joints.push_back(s);
      for (int c : s.cols) slerped[c] = true;
    }
  }

  for (Eigen::Index k = 0; k < m; ++k) {
    const double s = static_cast<double>(k) * src_fps / target_fps;
    Eigen::Index i0 = static_cast<Eigen::Index>(std::floor(s + kEps));
    double w = s - static_cast<double>(i0);
    if (w < kEps) w = 0.0;
    if (i0 >= n - 1) {
      i0 = n - 1;
      w = 0.0;
    }
    if (w == 0.0) {
      out.frames.row(k) = motion.frames.row(i0);
      continue;
    }
    const auto f0 = motion.frames.row(i0);
    const auto f1 = motion.frames.row(i0 + 1);
    for (Eigen::Index c = 0; c < motion.frames.cols(); ++c) {
      if (!slerped[c]) out.frames(k, c) = (1.0 - w) * f0[c] + w * f1[c];
    }
    for (const SlerpJoint& sj : slerp_joints) {
      Eigen::Matrix3d r0 = Eigen::Matrix3d::Identity();
      Eigen::Matrix3d r1 = Eigen::Matrix3d::Identity();
      Eigen::Vector3d ref;
      for (int a = 0; a < 3; ++a) {
        r0 = r0 * AxisRotation(sj.axes[a], f0[sj.cols[a]] * kDegToRad);
        r1 = r1 * AxisRotation(sj.axes[a], f1[sj.cols[a]] * kDegToRad);
        ref[a] = ((1.0 - w) * f0[sj.cols[a]] + w * f1[sj.cols[a]]) * kDegToRad;
      }
      const Eigen::Quaterniond q = Eigen::Quaterniond(r0).slerp(w, Eigen::Quaterniond(r1));
      const Eigen::Vector3d angles =
          MatrixToEulerNear(q.toRotationMatrix(), sj.axes[0], sj.axes[1], sj.axes[2], ref);
      for (int a = 0; a < 3; ++a) out.frames(k, sj.cols[a]) = angles[a] / kDegToRad;
    }
  }
  return out;
}

}  // namespace umbra::io
