#include "umbra/learn/labels.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "umbra/util/atomic_file.h"
#include "umbra/util/error.h"

namespace umbra::learn {
namespace {

namespace fs = std::filesystem;

std::string Trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

// Splits a CSV line; fields may be quoted ("a, b"), with "" for a quote inside.
std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cell += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.push_back(Trim(cell));
      cell.clear();
    } else {
      cell += c;
    }
  }
  out.push_back(Trim(cell));
  return out;
}

// The lines of a CSV file: header first; blank lines and lines starting with '#' skipped.
struct CsvLine {
  int number;
  std::vector<std::string> cells;
};
std::vector<CsvLine> ReadCsv(const fs::path& path, const char* what) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), "", std::string("cannot open the ") + what);
  std::vector<CsvLine> lines;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (number == 1 && line.size() >= 3 && line.compare(0, 3, "\xEF\xBB\xBF") == 0)
      line = line.substr(3);
    const std::string t = Trim(line);
    if (t.empty() || t[0] == '#') continue;
    lines.push_back({number, SplitCsv(t)});
  }
  if (lines.empty()) throw InputError(path.string(), "line 1", std::string("empty ") + what);
  return lines;
}

int Column(const CsvLine& header, const std::string& name) {
  for (size_t i = 0; i < header.cells.size(); ++i)
    if (header.cells[i] == name) return static_cast<int>(i);
  return -1;
}

int ParseInt(const std::string& text, const fs::path& path, int line, const std::string& column) {
  try {
    size_t used = 0;
    const long v = std::stol(text, &used);
    if (used == text.size() && v >= -1000000000L && v <= 1000000000L) return static_cast<int>(v);
  } catch (const std::exception&) {
  }
  throw InputError(path.string(), "line " + std::to_string(line),
                   "expected an integer " + column + ", got '" + text + "'");
}

void CheckLabelName(const std::string& label, const fs::path& path, int line) {
  if (label.empty())
    throw InputError(path.string(), "line " + std::to_string(line), "expected a label name");
  if (label.find_first_of(",\"") != std::string::npos)
    throw InputError(path.string(), "line " + std::to_string(line),
                     "label '" + label + "' contains a comma or quote");
}

bool IsRangeHeader(const CsvLine& h) {
  return Column(h, "label") >= 0 && Column(h, "first_frame") >= 0 && Column(h, "last_frame") >= 0;
}

}  // namespace

int FrameLabels::FindTrack(const std::string& name) const {
  for (size_t i = 0; i < tracks.size(); ++i)
    if (tracks[i] == name) return static_cast<int>(i);
  return -1;
}

std::string FrameLabels::At(int track, int frame) const {
  const auto it = std::lower_bound(frames.begin(), frames.end(), frame);
  if (it == frames.end() || *it != frame) return "";
  return labels[track][it - frames.begin()];
}

std::vector<LabelRange> ReadLabelRanges(const fs::path& path) {
  const auto lines = ReadCsv(path, "labels file");
  const CsvLine& h = lines[0];
  if (!IsRangeHeader(h))
    throw InputError(path.string(), "line " + std::to_string(h.number),
                     "expected the header track,label,first_frame,last_frame (track optional)");
  const int track = Column(h, "track"), label = Column(h, "label"),
            first = Column(h, "first_frame"), last = Column(h, "last_frame");
  std::vector<LabelRange> out;
  for (size_t i = 1; i < lines.size(); ++i) {
    const CsvLine& l = lines[i];
    if (l.cells.size() != h.cells.size())
      throw InputError(path.string(), "line " + std::to_string(l.number),
                       "expected " + std::to_string(h.cells.size()) + " columns, got " +
                           std::to_string(l.cells.size()));
    LabelRange r;
    if (track >= 0) r.track = l.cells[track];
    if (r.track.empty())
      throw InputError(path.string(), "line " + std::to_string(l.number), "empty track name");
    r.label = l.cells[label];
    CheckLabelName(r.label, path, l.number);
    r.first = ParseInt(l.cells[first], path, l.number, "first_frame");
    r.last = ParseInt(l.cells[last], path, l.number, "last_frame");
    if (r.last < r.first)
      throw InputError(path.string(), "line " + std::to_string(l.number),
                       "last_frame " + std::to_string(r.last) + " before first_frame " +
                           std::to_string(r.first));
    out.push_back(r);
  }
  return out;
}

void WriteLabelRanges(const fs::path& path, const std::vector<LabelRange>& ranges) {
  std::string text = "track,label,first_frame,last_frame\n";
  for (const auto& r : ranges)
    text += r.track + "," + r.label + "," + std::to_string(r.first) + "," + std::to_string(r.last) +
            "\n";
  WriteFileAtomically(path, text);
}

FrameLabels RangesToFrames(const std::vector<LabelRange>& ranges, int first_frame, int count) {
  FrameLabels out;
  for (int f = 0; f < count; ++f) out.frames.push_back(first_frame + f);
  for (const auto& r : ranges) {
    int t = out.FindTrack(r.track);
    if (t < 0) {
      out.tracks.push_back(r.track);
      out.labels.emplace_back(count);
      t = static_cast<int>(out.tracks.size()) - 1;
    }
    for (int f = std::max(r.first, first_frame); f <= std::min(r.last, first_frame + count - 1);
         ++f)
      out.labels[t][f - first_frame] = r.label;
  }
  return out;
}

std::vector<LabelRange> FramesToRanges(const FrameLabels& labels) {
  std::vector<LabelRange> out;
  for (size_t t = 0; t < labels.tracks.size(); ++t) {
    for (int i = 0; i < labels.num_frames();) {
      const std::string& l = labels.labels[t][i];
      int j = i + 1;
      while (j < labels.num_frames() && labels.labels[t][j] == l &&
             labels.frames[j] == labels.frames[j - 1] + 1)
        ++j;
      if (!l.empty() && l != kUnknownLabel)
        out.push_back({labels.tracks[t], l, labels.frames[i], labels.frames[j - 1]});
      i = j;
    }
  }
  return out;
}

FrameLabels ReadFrameLabels(const fs::path& path) {
  const auto lines = ReadCsv(path, "frame labels file");
  const CsvLine& h = lines[0];
  if (h.cells.size() < 2 || h.cells[0] != "frame")
    throw InputError(path.string(), "line " + std::to_string(h.number),
                     "expected the header frame,<track>[,<track>...]");
  FrameLabels out;
  for (size_t c = 1; c < h.cells.size(); ++c) {
    if (h.cells[c].empty())
      throw InputError(path.string(), "line " + std::to_string(h.number), "empty track name");
    if (out.FindTrack(h.cells[c]) >= 0)
      throw InputError(path.string(), "line " + std::to_string(h.number),
                       "track '" + h.cells[c] + "' appears twice");
    out.tracks.push_back(h.cells[c]);
    out.labels.emplace_back();
  }
  for (size_t i = 1; i < lines.size(); ++i) {
    const CsvLine& l = lines[i];
    if (l.cells.size() != h.cells.size())
      throw InputError(path.string(), "line " + std::to_string(l.number),
                       "expected " + std::to_string(h.cells.size()) + " columns, got " +
                           std::to_string(l.cells.size()));
    const int frame = ParseInt(l.cells[0], path, l.number, "frame");
    if (!out.frames.empty() && frame <= out.frames.back())
      throw InputError(path.string(), "line " + std::to_string(l.number),
                       "frame " + std::to_string(frame) + " after frame " +
                           std::to_string(out.frames.back()) + "; expected ascending frames");
    out.frames.push_back(frame);
    for (size_t c = 1; c < l.cells.size(); ++c) out.labels[c - 1].push_back(l.cells[c]);
  }
  return out;
}

void WriteFrameLabels(const fs::path& path, const FrameLabels& labels) {
  std::string text = "frame";
  for (const auto& t : labels.tracks) text += "," + t;
  text += "\n";
  for (int i = 0; i < labels.num_frames(); ++i) {
    text += std::to_string(labels.frames[i]);
    for (const auto& track : labels.labels) text += "," + track[i];
    text += "\n";
  }
  WriteFileAtomically(path, text);
}

FrameLabels ReadAnyLabels(const fs::path& path) {
  const auto lines = ReadCsv(path, "labels file");
  if (IsRangeHeader(lines[0])) {
    const auto ranges = ReadLabelRanges(path);
    if (ranges.empty()) return {};
    int lo = ranges[0].first, hi = ranges[0].last;
    for (const auto& r : ranges) lo = std::min(lo, r.first), hi = std::max(hi, r.last);
    return RangesToFrames(ranges, lo, hi - lo + 1);
  }
  if (!lines[0].cells.empty() && lines[0].cells[0] == "frame") return ReadFrameLabels(path);
  throw InputError(path.string(), "line " + std::to_string(lines[0].number),
                   "expected a frame labels header (frame,<track>...) or a range header "
                   "(track,label,first_frame,last_frame)");
}

std::map<std::string, std::vector<TimedLabel>> ReadClipLabels(const fs::path& path) {
  const auto lines = ReadCsv(path, "clip label table");
  const CsvLine& h = lines[0];
  const int clip = Column(h, "clip"), label = Column(h, "label"),
            first = Column(h, "first_frame_120fps"), last = Column(h, "last_frame_120fps"),
            track = Column(h, "track");
  if (clip < 0 || label < 0 || first < 0 || last < 0)
    throw InputError(path.string(), "line " + std::to_string(h.number),
                     "expected the header clip,label,first_frame_120fps,last_frame_120fps");
  // Offsets of the stored files against CMU's 120 fps numbering (manifest.csv, optional).
  std::map<std::string, int> offsets;
  const fs::path manifest = path.parent_path() / "manifest.csv";
  if (fs::exists(manifest)) {
    const auto m = ReadCsv(manifest, "manifest");
    const int mclip = Column(m[0], "clip"), moffset = Column(m[0], "file_frame_offset_120fps");
    if (mclip < 0 || moffset < 0)
      throw InputError(manifest.string(), "line " + std::to_string(m[0].number),
                       "expected the columns clip and file_frame_offset_120fps");
    for (size_t i = 1; i < m.size(); ++i) {
      if (static_cast<int>(m[i].cells.size()) <= std::max(mclip, moffset))
        throw InputError(manifest.string(), "line " + std::to_string(m[i].number),
                         "too few columns");
      offsets[m[i].cells[mclip]] =
          ParseInt(m[i].cells[moffset], manifest, m[i].number, "file_frame_offset_120fps");
    }
  }
  std::map<std::string, std::vector<TimedLabel>> out;
  for (size_t i = 1; i < lines.size(); ++i) {
    const CsvLine& l = lines[i];
    if (l.cells.size() != h.cells.size())
      throw InputError(path.string(), "line " + std::to_string(l.number),
                       "expected " + std::to_string(h.cells.size()) + " columns, got " +
                           std::to_string(l.cells.size()));
    TimedLabel t;
    if (track >= 0) t.track = l.cells[track];
    t.label = l.cells[label];
    CheckLabelName(t.label, path, l.number);
    const int a = ParseInt(l.cells[first], path, l.number, "first_frame_120fps");
    const int b = ParseInt(l.cells[last], path, l.number, "last_frame_120fps");
    if (b < a)
      throw InputError(path.string(), "line " + std::to_string(l.number),
                       "last frame before the first");
    const auto it = offsets.find(l.cells[clip]);
    const int offset = it == offsets.end() ? 0 : it->second;
    t.start_s = (a - offset) / 120.0;
    t.end_s = (b - offset) / 120.0;
    out[l.cells[clip]].push_back(t);
  }
  return out;
}

std::vector<LabelRange> TimedToRanges(const std::vector<TimedLabel>& labels, double fps,
                                      double start_s, int first_frame, int count) {
  std::vector<LabelRange> out;
  for (const auto& t : labels) {
    const int a = std::max(0, static_cast<int>(std::ceil((t.start_s - start_s) * fps - 1e-6)));
    const int b =
        std::min(count - 1, static_cast<int>(std::floor((t.end_s - start_s) * fps + 1e-6)));
    if (b < a) continue;
    out.push_back({t.track, t.label, first_frame + a, first_frame + b});
  }
  return out;
}

}  // namespace umbra::learn
