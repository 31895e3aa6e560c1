#include "umbra/io/capture.h"

#include <toml++/toml.h>

#include <Eigen/LU>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <set>
#include <sstream>

#include "umbra/body/pose.h"
#include "umbra/body/skeleton.h"
#include "umbra/body/surface.h"
#include "umbra/camera/calibration_io.h"
#include "umbra/io/motion_file.h"
#include "umbra/util/atomic_file.h"
#include "umbra/util/error.h"
#include "umbra/util/toml_file.h"

namespace umbra::io {
namespace fs = std::filesystem;
namespace {

constexpr const char* kShapeFormat = "umbra-shape";
constexpr int kShapeVersion = 1;

// ---- writing --------------------------------------------------------------------------------

// Shortest text that reads back to the same double, always a valid TOML/JSON float.
std::string Num(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string TomlQuote(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  return out + "\"";
}

std::string Vec(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (int i = 0; i < v.size(); ++i) s += (i ? ", " : "") + Num(v[i]);
  return s + "]";
}

std::string Box(const CaptureBox& b) {
  return "name = " + TomlQuote(b.name) + "\ncentre = " + Vec(b.centre) + "\nsize = " + Vec(b.size) +
         "\nyaw_deg = " + Num(b.yaw_deg) + "\n";
}

void WriteText(const fs::path& path, const std::string& text) {
  if (!path.parent_path().empty()) {
    std::error_code ec;
    fs::create_directories(path.parent_path(), ec);
  }
  WriteFileAtomically(path, text);
}

// ---- reading --------------------------------------------------------------------------------

std::string TypeName(const toml::node& n) {
  std::ostringstream s;
  s << n.type();
  return s.str();
}

std::string Line(const toml::node& n) {
  return n.source().begin.line > 0 ? " (line " + std::to_string(n.source().begin.line) + ")" : "";
}

// Reads one TOML table, remembering the keys used so that Finish() can refuse unknown ones.
// Frame numbers and counts of a capture: 1e9 frames are 463 days at 25 fps.
constexpr std::int64_t kMaxFrames = 1000000000;

class TableReader {
 public:
  TableReader(const toml::table& table, std::string prefix, std::string src)
      : table_(table), prefix_(std::move(prefix)), src_(std::move(src)) {}

  std::string Key(const std::string& k) const {
    return "key " + (prefix_.empty() ? k : prefix_ + "." + k);
  }
  const toml::node* Get(const std::string& k) {
    used_.insert(k);
    return table_.get(k);
  }
  const toml::node& Require(const std::string& k) {
    const toml::node* n = Get(k);
    if (!n) throw InputError(src_, Key(k) + Line(table_), "missing");
    return *n;
  }
  [[noreturn]] void Fail(const std::string& k, const toml::node& n, const std::string& what) {
    throw InputError(src_, Key(k) + Line(n), what);
  }
  // Every number of a capture.toml is finite and within +-kMaxMagnitude (1e9: a thousand
  // kilometres in mm); keys with a narrower documented range check it themselves.
  static constexpr double kMaxMagnitude = 1e9;
  double Number(const std::string& k, const toml::node& n) {
    double v = 0;
    if (const auto* i = n.as_integer()) {
      v = static_cast<double>(i->get());
    } else if (const auto* f = n.as_floating_point()) {
      if (!std::isfinite(f->get())) Fail(k, n, "expected a finite number");
      v = f->get();
    } else {
      Fail(k, n, "expected a number, got a " + TypeName(n));
    }
    if (std::abs(v) > kMaxMagnitude) Fail(k, n, "expected a number within +-1e9");
    return v;
  }
  // An integer read at full width (64 bits) and refused outside [lo, hi] instead of truncated.
  int Int(const std::string& k, const toml::node& n, std::int64_t lo, std::int64_t hi) {
    const std::int64_t v = Integer(k, n);
    if (v < lo || v > hi)
      Fail(k, n,
           "expected an integer from " + std::to_string(lo) + " to " + std::to_string(hi) +
               ", got " + std::to_string(v));
    return static_cast<int>(v);
  }
  int Int(const std::string& k, std::int64_t lo, std::int64_t hi) {
    return Int(k, Require(k), lo, hi);
  }
  int Int(const std::string& k, int fallback, std::int64_t lo, std::int64_t hi) {
    const toml::node* n = Get(k);
    return n ? Int(k, *n, lo, hi) : fallback;
  }
  double Number(const std::string& k) { return Number(k, Require(k)); }
  double Number(const std::string& k, double fallback) {
    const toml::node* n = Get(k);
    return n ? Number(k, *n) : fallback;
  }
  std::int64_t Integer(const std::string& k, const toml::node& n) {
    if (const auto* i = n.as_integer()) return i->get();
    Fail(k, n, "expected an integer, got a " + TypeName(n));
  }
  std::int64_t Integer(const std::string& k) { return Integer(k, Require(k)); }
  std::int64_t Integer(const std::string& k, std::int64_t fallback) {
    const toml::node* n = Get(k);
    return n ? Integer(k, *n) : fallback;
  }
  std::string String(const std::string& k, const toml::node& n) {
    if (const auto* s = n.as_string()) return s->get();
    Fail(k, n, "expected a string, got a " + TypeName(n));
  }
  std::string String(const std::string& k) { return String(k, Require(k)); }
  std::string String(const std::string& k, const std::string& fallback) {
    const toml::node* n = Get(k);
    return n ? String(k, *n) : fallback;
  }
  bool Bool(const std::string& k, bool fallback) {
    const toml::node* n = Get(k);
    if (!n) return fallback;
    if (const auto* b = n->as_boolean()) return b->get();
    Fail(k, *n, "expected true or false, got a " + TypeName(*n));
  }
  std::vector<double> Numbers(const std::string& k, const toml::node& n, int size) {
    const toml::array* a = n.as_array();
    if (!a) Fail(k, n, "expected an array of numbers, got a " + TypeName(n));
    if (size >= 0 && static_cast<int>(a->size()) != size)
      Fail(k, n, "expected " + std::to_string(size) + " numbers, got " + std::to_string(a->size()));
    std::vector<double> out;
    for (std::size_t i = 0; i < a->size(); ++i)
      out.push_back(Number(k + "[" + std::to_string(i) + "]", *a->get(i)));
    return out;
  }
  Eigen::Vector3d Vec3(const std::string& k) {
    const auto v = Numbers(k, Require(k), 3);
    return {v[0], v[1], v[2]};
  }
  Eigen::Vector3d Vec3(const std::string& k, const Eigen::Vector3d& fallback) {
    const toml::node* n = Get(k);
    if (!n) return fallback;
    const auto v = Numbers(k, *n, 3);
    return {v[0], v[1], v[2]};
  }
  std::vector<std::string> Strings(const std::string& k, const toml::node& n) {
    const toml::array* a = n.as_array();
    if (!a) Fail(k, n, "expected an array of strings, got a " + TypeName(n));
    std::vector<std::string> out;
    for (std::size_t i = 0; i < a->size(); ++i)
      out.push_back(String(k + "[" + std::to_string(i) + "]", *a->get(i)));
    return out;
  }
  const toml::table* Table(const std::string& k) {
    const toml::node* n = Get(k);
    if (!n) return nullptr;
    if (const toml::table* t = n->as_table()) return t;
    Fail(k, *n, "expected a table, got a " + TypeName(*n));
  }
  // Tables of an array of tables [[k]].
  std::vector<const toml::table*> Tables(const std::string& k) {
    std::vector<const toml::table*> out;
    const toml::node* n = Get(k);
    if (!n) return out;
    const toml::array* a = n->as_array();
    if (!a) Fail(k, *n, "expected an array of tables [[" + k + "]], got a " + TypeName(*n));
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::table* t = a->get(i)->as_table();
      if (!t) Fail(k + "[" + std::to_string(i) + "]", *a->get(i), "expected a table");
      out.push_back(t);
    }
    return out;
  }
  // Refuses keys that were never asked for.
  void Finish() const {
    for (auto&& [key, node] : table_) {
      const std::string k(key.str());
      if (!used_.count(k)) throw InputError(src_, Key(k) + Line(node), "unknown key");
    }
  }
  const std::string& src() const { return src_; }
  const std::string& prefix() const { return prefix_; }

 private:
  const toml::table& table_;
  std::string prefix_;
  std::string src_;
  std::set<std::string> used_;
};

CaptureBox ReadBox(const toml::table& t, const std::string& prefix, const std::string& src) {
  TableReader r(t, prefix, src);
  CaptureBox b;
  b.name = r.String("name", "");
  b.centre = r.Vec3("centre");
  b.size = r.Vec3("size");
  b.yaw_deg = r.Number("yaw_deg", 0.0);
  for (int i = 0; i < 3; ++i)
    if (!(b.size[i] > 0)) throw InputError(src, r.Key("size"), "expected positive sizes (mm)");
  r.Finish();
  return b;
}

std::vector<std::vector<Eigen::Vector2d>> ReadPolygons(TableReader& r, const std::string& k) {
  std::vector<std::vector<Eigen::Vector2d>> out;
  const toml::node* n = r.Get(k);
  if (!n) return out;
  const toml::array* polys = n->as_array();
  if (!polys) r.Fail(k, *n, "expected an array of polygons [[[u, v], ...], ...]");
  for (std::size_t p = 0; p < polys->size(); ++p) {
    const std::string kp = k + "[" + std::to_string(p) + "]";
    const toml::array* poly = polys->get(p)->as_array();
    if (!poly || poly->size() < 3)
      r.Fail(kp, *polys->get(p), "expected a polygon of at least 3 [u, v] points");
    std::vector<Eigen::Vector2d> pts;
    for (std::size_t i = 0; i < poly->size(); ++i) {
      const auto uv = r.Numbers(kp + "[" + std::to_string(i) + "]", *poly->get(i), 2);
      pts.emplace_back(uv[0], uv[1]);
    }
    out.push_back(std::move(pts));
  }
  return out;
}

body::Shape ShapeFromJson(const nlohmann::json& j, const std::string& src,
                          const std::string& prefix) {
  auto numbers = [&](const char* key, int size) {
    const std::string where = "key " + prefix + key;
    if (!j.contains(key)) throw InputError(src, where, "missing");
    const auto& a = j[key];
    if (!a.is_array()) throw InputError(src, where, "expected an array of numbers");
    if (size >= 0 && static_cast<int>(a.size()) != size)
      throw InputError(
          src, where,
          "expected " + std::to_string(size) + " numbers, got " + std::to_string(a.size()));
    std::vector<double> v;
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (!a[i].is_number())
        throw InputError(src, where + "[" + std::to_string(i) + "]", "expected a number");
      v.push_back(a[i].get<double>());
    }
    return v;
  };
  body::Shape shape;
  const auto lengths = numbers("lengths_mm", body::kNumLengths);
  for (int i = 0; i < body::kNumLengths; ++i) shape.lengths[i] = lengths[i];
  const auto scales = numbers("slice_scales_mm", 6 * body::SurfaceTemplate::Get().num_slices());
  shape.slice_scales = Eigen::Map<const Eigen::VectorXd>(scales.data(), scales.size());
  try {
    body::BodyModel check(shape);
  } catch (const InputError& e) {
    throw InputError(src, "key " + prefix + "slice_scales_mm", e.what());
  }
  return shape;
}

// A Camera under another name (calibration files may name cameras differently).
camera::Camera Renamed(const camera::Camera& c, const std::string& name) {
  if (c.name() == name) return c;
  return camera::Camera(name, c.width(), c.height(), c.CameraMatrix(), c.distortion(), c.rotation(),
                        c.translation());
}

}  // namespace

// ---- patterns ---------------------------------------------------------------------------------

namespace {
// Splits a pattern into prefix, conversion spec and suffix; false unless exactly one integer
// conversion. Literal percent signs ("%%") stay escaped in prefix/suffix.
bool SplitPattern(const std::string& p, std::string& spec, std::size_t& begin, std::size_t& end) {
  int conversions = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p[i] != '%') continue;
    if (i + 1 < p.size() && p[i + 1] == '%') {
      ++i;
      continue;
    }
    std::size_t j = i + 1;
    while (j < p.size() && (p[j] == '0' || p[j] == '-')) ++j;
    const std::size_t width_begin = j;
    while (j < p.size() && std::isdigit(static_cast<unsigned char>(p[j]))) ++j;
    if (j >= p.size() || (p[j] != 'd' && p[j] != 'i' && p[j] != 'u')) return false;
    if (j - width_begin > 4) return false;  // width at most 4 digits (flags not counted)
    spec = p.substr(i, j - i + 1);
    begin = i;
    end = j + 1;
    ++conversions;
    i = j;
  }
  return conversions == 1;
}

std::string Unescape(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    out += s[i];
    if (s[i] == '%' && i + 1 < s.size() && s[i + 1] == '%') ++i;
  }
  return out;
}
}  // namespace

// A frame cut short is refused: a JPEG must end with its EOI marker (FF D9), a PNG with its IEND
// chunk.
cv::Mat ReadImageFile(const fs::path& path, const std::string& where, int flags) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto starts = [&](std::string_view magic) { return bytes.rfind(magic, 0) == 0; };
  std::size_t end = bytes.size();
  if (starts("\xFF\xD8")) {
    while (end > 2 && (bytes[end - 1] == '\0' || bytes[end - 1] == '\n')) --end;  // padding
    if (end < 4 || bytes.compare(end - 2, 2, "\xFF\xD9") != 0)
      throw InputError(path.string(), where,
                       "truncated JPEG (no end-of-image marker): the file was cut short");
  } else if (starts("\x89PNG\r\n\x1A\n")) {
    if (end < 12 || bytes.compare(end - 8, 4, "IEND") != 0)
      throw InputError(path.string(), where,
                       "truncated PNG (no IEND chunk): the file was cut short");
  }
  const std::vector<uchar> data(bytes.begin(), bytes.end());
  return cv::imdecode(data, flags);
}

bool IsFramePattern(const std::string& pattern) {
  std::string spec;
  std::size_t b = 0, e = 0;
  return SplitPattern(pattern, spec, b, e);
}

std::string FormatFramePath(const std::string& pattern, int frame) {
  std::string spec;
  std::size_t b = 0, e = 0;
  if (!SplitPattern(pattern, spec, b, e))
    throw InputError(pattern, "",
                     "not a frame pattern: expected exactly one integer conversion such as %06d");
  if (spec.back() != 'd') spec.back() = 'd';
  char buf[64];
  std::snprintf(buf, sizeof buf, spec.c_str(), frame);
  return Unescape(pattern.substr(0, b)) + buf + Unescape(pattern.substr(e));
}

// ---- shape files --------------------------------------------------------------------------

void WriteShapeFile(const fs::path& path, const body::Shape& shape) {
  const Eigen::VectorXd scales = shape.slice_scales.size() == 0
                                     ? body::SurfaceTemplate::Get().MeanScales()
                                     : shape.slice_scales;
  std::string o = "{\n  \"format\": \"" + std::string(kShapeFormat) +
                  "\",\n  \"version\": " + std::to_string(kShapeVersion) +
                  ",\n  \"units\": \"mm (lengths l1..l43; 6 scales t+,t-,n+,n-,b+,b- per "
                  "slice)\",\n  \"lengths_mm\": " +
                  Vec(shape.lengths) + ",\n  \"slice_scales_mm\": " + Vec(scales) + "\n}\n";
  WriteText(path, o);
}

body::Shape ReadShapeFile(const fs::path& path) {
  const std::string src = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(src, "", "cannot open shape file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(src, "byte " + std::to_string(e.byte), "not valid JSON");
  } catch (const nlohmann::json::exception& e) {  // e.g. a number beyond double
    throw InputError(src, "", std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("format") || !j["format"].is_string())
    throw InputError(src, "key format", "expected \"umbra-shape\" or \"umbra-motion\"");
  const std::string format = j["format"].get<std::string>();
  if (format == "umbra-motion") return ReadMotion(path).shape;
  if (format != kShapeFormat)
    throw InputError(src, "key format",
                     "expected \"umbra-shape\" or \"umbra-motion\", got \"" + format + "\"");
  if (!j.contains("version") || !j["version"].is_number_integer() ||
      j["version"].get<int>() != kShapeVersion)
    throw InputError(src, "key version", "expected 1");
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.key() != "format" && it.key() != "version" && it.key() != "units" &&
        it.key() != "lengths_mm" && it.key() != "slice_scales_mm")
      throw InputError(src, "key " + it.key(), "unknown key");
  return ShapeFromJson(j, src, "");
}

// ---- Capture ------------------------------------------------------------------------------

fs::path Capture::Resolve(const std::string& relative) const {
  const fs::path p(relative);
  return p.is_absolute() ? p : root / p;
}

int Capture::FindCamera(const std::string& name) const {
  for (std::size_t i = 0; i < cameras.size(); ++i)
    if (cameras[i].name == name) return static_cast<int>(i);
  return -1;
}

std::string CaptureToml(const Capture& c, const fs::path& dir) {
  const std::string toml_path = (dir / "capture.toml").string();
  if (c.rig.size() != c.cameras.size())
    throw InputError(toml_path, "cameras",
                     "the capture has " + std::to_string(c.cameras.size()) + " cameras but " +
                         std::to_string(c.rig.size()) + " calibrations");
  std::ostringstream o;
  o << "# umbra capture: one recording, real or simulated. Format: docs/capture-format.md.\n"
    << "# Paths are relative to this file's folder; units mm, deg, s.\n";
  o << "format = " << TomlQuote(kCaptureFormat) << "\nversion = " << kCaptureVersion << "\n";
  if (!c.generator.empty()) o << "generator = " << TomlQuote(c.generator) << "\n";
  o << "fps = " << Num(c.fps) << "\nrealism = " << TomlQuote(c.realism) << "\nseed = " << c.seed
    << "\nimage_size = [" << c.width << ", " << c.height << "]\n";
  if (!c.rig_calibration.empty()) o << "rig_calibration = " << TomlQuote(c.rig_calibration) << "\n";
  o << "\n[frames]\nstart = " << c.first_frame << "\ncount = " << c.frame_count << "\n";
  if (c.calibration_note.present) {
    const CaptureCalibrationNote& n = c.calibration_note;
    o << "\n[calibration]  # umbra world = scale * rotation * original world + translation\n"
      << "rotation = [";
    for (int r = 0; r < 3; ++r) o << (r ? ", " : "") << Vec(n.rotation.row(r).transpose());
    o << "]\ntranslation = " << Vec(n.translation) << "\nscale = " << Num(n.scale) << "\n";
    if (!n.floor.empty()) o << "floor = " << TomlQuote(n.floor) << "\n";
    if (!n.notes.empty()) o << "notes = " << TomlQuote(n.notes) << "\n";
  }
  for (const CaptureCamera& cam : c.cameras) {
    o << "\n[[cameras]]\nname = " << TomlQuote(cam.name)
      << "\ncalibration = " << TomlQuote(cam.calibration) << "\n";
    if (!cam.original_calibration.empty())
      o << "original_calibration = " << TomlQuote(cam.original_calibration) << "\n";
    o << "images = " << TomlQuote(cam.images) << "\n";
    if (cam.frame_offset != 0) o << "frame_offset = " << cam.frame_offset << "\n";
    if (cam.images_decoded_frames > 0)
      o << "images_decoded_frames = " << cam.images_decoded_frames << "\n";
    if (!cam.silhouettes.empty()) o << "silhouettes = " << TomlQuote(cam.silhouettes) << "\n";
    if (!cam.labels.empty()) o << "labels = " << TomlQuote(cam.labels) << "\n";
    if (!cam.background.empty())
      o << "background = " << TomlQuote(cam.background)
        << "\nbackground_frames = " << cam.background_frames << "\n";
    if (cam.background_decoded_frames > 0)
      o << "background_decoded_frames = " << cam.background_decoded_frames << "\n";
    if (!cam.blocking.empty()) {
      o << "blocking = [";
      for (std::size_t p = 0; p < cam.blocking.size(); ++p) {
        o << (p ? ", " : "") << "[";
        for (std::size_t i = 0; i < cam.blocking[p].size(); ++i)
          o << (i ? ", " : "") << "[" << Num(cam.blocking[p][i].x()) << ", "
            << Num(cam.blocking[p][i].y()) << "]";
        o << "]";
      }
      o << "]\n";
    }
  }
  const SceneLayers& s = c.scene;
  o << "\n[scene]\nfloor_z = " << Num(s.floor_z) << "\n";
  if (s.light_direction.norm() > 0) o << "light_direction = " << Vec(s.light_direction) << "\n";
  for (const CaptureBox& b : s.furniture) o << "\n[[scene.furniture]]\n" << Box(b);
  o << "\n[scene.occluder]\ntype = " << TomlQuote(s.occluder) << "\n";
  for (const CaptureBox& b : s.occluder_boxes) o << "\n[[scene.occluder.boxes]]\n" << Box(b);
  o << "\n[scene.dynamic]\ntype = " << TomlQuote(s.dynamic.type) << "\n";
  if (s.dynamic.type == "door") {
    o << "hinge = " << Vec(s.dynamic.hinge) << "\nsize = " << Vec(s.dynamic.size)
      << "\nclosed_yaw_deg = " << Num(s.dynamic.closed_yaw_deg)
      << "\nswing_deg = " << Num(s.dynamic.swing_deg) << "\nperiod_s = " << Num(s.dynamic.period_s)
      << "\n";
  } else if (s.dynamic.type == "box") {
    o << "attached_to = " << TomlQuote(s.dynamic.attached_to)
      << "\noffset = " << Vec(s.dynamic.offset) << "\nsize = " << Vec(s.dynamic.size) << "\n";
  }
  o << "\n[scene.second_person]\nenabled = " << (s.second_person ? "true" : "false") << "\n";
  if (!s.second_person_motion.empty())
    o << "motion = " << TomlQuote(s.second_person_motion) << "\n";

  for (const CaptureSubject& sub : c.subjects) {
    o << "\n[[subjects]]\nname = " << TomlQuote(sub.name) << "\n";
    if (!sub.shape_file.empty()) o << "shape = " << TomlQuote(sub.shape_file) << "\n";
    if (!sub.initial_set.empty()) {
      const body::ParameterSet& set = body::ParameterSet::Get(sub.initial_set, toml_path);
      if (sub.initial_values.size() != set.size())
        throw InputError(
            toml_path, "subjects.initial_pose",
            "expected " + std::to_string(set.size()) + " values for set '" + sub.initial_set + "'");
      o << "\n[subjects.initial_pose]\nset = " << TomlQuote(sub.initial_set) << "\nparameters = [";
      for (int i = 0; i < set.size(); ++i) o << (i ? ", " : "") << TomlQuote(set.parameter(i).name);
      o << "]\nvalues = " << Vec(sub.initial_values) << "\n";
    }
    if (sub.shape_file.empty() && sub.shape) {
      const Eigen::VectorXd scales = sub.shape->slice_scales.size() == 0
                                         ? body::SurfaceTemplate::Get().MeanScales()
                                         : sub.shape->slice_scales;
      o << "\n[subjects.shape]\nlengths_mm = " << Vec(sub.shape->lengths)
        << "\nslice_scales_mm = " << Vec(scales) << "\n";
    }
  }
  const CaptureGroundTruth& g = c.groundtruth;
  if (!g.joints.empty() || !g.motion.empty() || !g.shape.empty() || !g.notes.empty()) {
    o << "\n[groundtruth]\n";
    if (!g.joints.empty()) o << "joints = " << TomlQuote(g.joints) << "\n";
    if (!g.motion.empty()) o << "motion = " << TomlQuote(g.motion) << "\n";
    if (!g.shape.empty()) o << "shape = " << TomlQuote(g.shape) << "\n";
    if (!g.notes.empty()) o << "notes = " << TomlQuote(g.notes) << "\n";
  }
  return o.str();
}

void WriteCapture(const Capture& c, const fs::path& dir) {
  WriteText(dir / "capture.toml", CaptureToml(c, dir));
  const std::string toml_path = (dir / "capture.toml").string();
  for (std::size_t i = 0; i < c.cameras.size(); ++i) {
    const std::string& file = c.cameras[i].calibration;
    if (file.empty() || file == c.rig_calibration) continue;
    const fs::path p = fs::path(file).is_absolute() ? fs::path(file) : dir / file;
    std::error_code ec;
    fs::create_directories(p.parent_path(), ec);
    camera::WriteOpenCvCalibration(p, Renamed(c.rig[i], c.cameras[i].name));
  }
  if (!c.rig_calibration.empty()) {
    const fs::path p = dir / c.rig_calibration;
    if (p.extension() != ".toml")
      throw InputError(toml_path, "rig_calibration",
                       "only Pose2Sim .toml rig files are written, got " + c.rig_calibration);
    std::error_code ec;
    fs::create_directories(p.parent_path(), ec);
    std::vector<camera::Camera> cams;
    for (std::size_t i = 0; i < c.cameras.size(); ++i)
      cams.push_back(Renamed(c.rig[i], c.cameras[i].name));
    camera::WritePose2Sim(p, camera::Rig(std::move(cams)));
  }
  for (const CaptureSubject& sub : c.subjects)
    if (!sub.shape_file.empty() && sub.shape) WriteShapeFile(dir / sub.shape_file, *sub.shape);
}

Capture ReadCapture(const fs::path& path) {
  fs::path file = path;
  std::error_code ec;
  if (fs::is_directory(path, ec)) file = path / "capture.toml";
  const std::string src = file.string();
  if (!fs::exists(file, ec))
    throw InputError(src, "",
                     fs::is_directory(path, ec)
                         ? "no capture.toml in this folder: not a capture directory"
                         : "no such capture file or folder");
  const toml::table root = ParseTomlFile(src);
  Capture c;
  c.root = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  TableReader r(root, "", src);
  if (r.String("format") != kCaptureFormat)
    throw InputError(src, "key format", std::string("expected \"") + kCaptureFormat + "\"");
  const std::int64_t version = r.Integer("version");  // compared at full width
  if (version != kCaptureVersion)
    throw InputError(src, "key version",
                     "unsupported version " + std::to_string(version) + " (this umbra reads " +
                         std::to_string(kCaptureVersion) + ")");
  c.version = kCaptureVersion;
  c.generator = r.String("generator", "");
  c.fps = r.Number("fps");
  if (!(c.fps > 0)) throw InputError(src, "key fps", "expected a positive frame rate");
  if (c.fps > 1000) throw InputError(src, "key fps", "expected a frame rate of at most 1000");
  c.realism = r.String("realism", "real");
  if (c.realism != "clean" && c.realism != "realistic" && c.realism != "real")
    throw InputError(src, "key realism",
                     "expected \"clean\", \"realistic\" or \"real\", got \"" + c.realism + "\"");
  const std::int64_t seed = r.Integer("seed", 0);
  if (seed < 0) throw InputError(src, "key seed", "expected a non-negative integer");
  c.seed = static_cast<std::uint64_t>(seed);
  {
    const auto size = r.Numbers("image_size", r.Require("image_size"), 2);
    if (size[0] != std::floor(size[0]) || size[1] != std::floor(size[1]) || size[0] < 1 ||
        size[1] < 1 || size[0] > 100000 || size[1] > 100000)
      throw InputError(src, "key image_size",
                       "expected [width, height] in whole pixels, 1 to 100000 each");
    c.width = static_cast<int>(size[0]);
    c.height = static_cast<int>(size[1]);
  }
  c.rig_calibration = r.String("rig_calibration", "");

  const toml::table* frames = r.Table("frames");
  if (!frames) throw InputError(src, "key frames", "missing [frames] table (start, count)");
  {
    TableReader fr(*frames, "frames", src);
    const std::int64_t start = fr.Integer("start");
    const std::int64_t count = fr.Integer("count");
    if (start < 0) throw InputError(src, "key frames.start", "expected >= 0");
    if (count < 1) throw InputError(src, "key frames.count", "expected at least one frame");
    c.first_frame = fr.Int("start", 0, kMaxFrames);
    c.frame_count = fr.Int("count", 1, kMaxFrames);
    fr.Finish();
  }

  if (const toml::table* cal = r.Table("calibration")) {
    TableReader cr(*cal, "calibration", src);
    CaptureCalibrationNote& n = c.calibration_note;
    n.present = true;
    const toml::node& rot = cr.Require("rotation");
    const toml::array* rows = rot.as_array();
    if (!rows || rows->size() != 3)
      cr.Fail("rotation", rot, "expected a 3x3 matrix [[r00, r01, r02], [...], [...]]");
    for (int i = 0; i < 3; ++i) {
      const auto row = cr.Numbers("rotation[" + std::to_string(i) + "]", *rows->get(i), 3);
      for (int j = 0; j < 3; ++j) n.rotation(i, j) = row[j];
    }
    if (!(n.rotation * n.rotation.transpose()).isIdentity(1e-6) || n.rotation.determinant() < 0)
      cr.Fail("rotation", rot, "expected a rotation matrix (orthonormal, determinant +1)");
    n.translation = cr.Vec3("translation");
    n.scale = cr.Number("scale");
    if (!(n.scale > 0)) throw InputError(src, cr.Key("scale"), "expected a positive number");
    n.floor = cr.String("floor", "");
    n.notes = cr.String("notes", "");
    cr.Finish();
  }

  const auto cams = r.Tables("cameras");
  if (cams.empty()) throw InputError(src, "key cameras", "missing: no [[cameras]] table");
  std::map<std::string, camera::Rig> loaded;  // calibration file -> rig
  std::vector<camera::Camera> rig;
  for (std::size_t i = 0; i < cams.size(); ++i) {
    const std::string prefix = "cameras[" + std::to_string(i) + "]";
    TableReader cr(*cams[i], prefix, src);
    CaptureCamera cam;
    cam.name = cr.String("name");
    if (cam.name.empty()) throw InputError(src, cr.Key("name"), "must not be empty");
    if (c.FindCamera(cam.name) >= 0)
      throw InputError(src, cr.Key("name"), "camera '" + cam.name + "' is listed twice");
    cam.calibration = cr.String("calibration");
    cam.images = cr.String("images");
    cam.silhouettes = cr.String("silhouettes", "");
    cam.labels = cr.String("labels", "");
    cam.background = cr.String("background", "");
    cam.background_frames = cr.Int("background_frames", 0, 0, kMaxFrames);
    cam.original_calibration = cr.String("original_calibration", "");
    cam.frame_offset = cr.Int("frame_offset", 0, -kMaxFrames, kMaxFrames);
    auto decoded = [&](const char* key, const std::string& stream) {
      const std::int64_t v = cr.Integer(key, 0);
      if (!cr.Get(key)) return 0;
      if (v < 1) throw InputError(src, cr.Key(key), "expected the number of decoded frames (>= 1)");
      if (stream.empty() || IsFramePattern(stream))
        throw InputError(src, cr.Key(key), "given without a video file to count");
      return cr.Int(key, 0, 1, kMaxFrames);
    };
    cam.images_decoded_frames = decoded("images_decoded_frames", cr.String("images", ""));
    cam.background_decoded_frames =
        decoded("background_decoded_frames", cr.String("background", ""));
    if (!cam.background.empty() && cam.background_frames < 1)
      throw InputError(src, cr.Key("background_frames"),
                       "expected the number of background frames (>= 1) with a background clip");
    if (cam.background.empty() && cam.background_frames != 0)
      throw InputError(src, cr.Key("background_frames"), "given without a background clip");
    for (const char* key : {"images", "silhouettes", "labels", "background"}) {
      const std::string& v = std::string(key) == "images"        ? cam.images
                             : std::string(key) == "silhouettes" ? cam.silhouettes
                             : std::string(key) == "labels"      ? cam.labels
                                                                 : cam.background;
      if (v.find('%') != std::string::npos && !IsFramePattern(v))
        throw InputError(src, cr.Key(key),
                         "'" + v +
                             "' is not a frame pattern: expected exactly one integer conversion "
                             "such as %06d (a video file name must not contain %)");
    }
    if (cam.images.empty()) throw InputError(src, cr.Key("images"), "must not be empty");
    cam.blocking = ReadPolygons(cr, "blocking");
    cr.Finish();

    // The calibration.
    const fs::path cal = c.Resolve(cam.calibration);
    if (!fs::exists(cal, ec))
      throw InputError(src, cr.Key("calibration"), "file not found: " + cal.string());
    auto it = loaded.find(cal.string());
    if (it == loaded.end()) {
      // Without the capture's size first, so that a disagreeing size is reported below with
      // both numbers; a file that lacks the size (e.g. some OpenCV XML) takes image_size.
      camera::Rig file_rig;
      try {
        file_rig = camera::ReadRig(cal);
      } catch (const InputError&) {
        file_rig = camera::ReadRig(cal, camera::ImageSize{c.width, c.height});
      }
      it = loaded.emplace(cal.string(), std::move(file_rig)).first;
    }
    const camera::Rig& file_rig = it->second;
    const camera::Camera* found = file_rig.size() == 1 ? &file_rig[0] : file_rig.Find(cam.name);
    if (!found)
      throw InputError(src, cr.Key("calibration"),
                       cal.string() + " holds no camera named '" + cam.name + "'");
    if (found->width() != c.width || found->height() != c.height)
      throw InputError(src, cr.Key("calibration"),
                       "the calibration " + cal.string() + " is for " +
                           std::to_string(found->width()) + "x" + std::to_string(found->height()) +
                           " images, but image_size is " + std::to_string(c.width) + "x" +
                           std::to_string(c.height));
    rig.push_back(Renamed(*found, cam.name));
    c.cameras.push_back(std::move(cam));
  }
  c.rig = camera::Rig(std::move(rig));
  if (!c.rig_calibration.empty() && !fs::exists(c.Resolve(c.rig_calibration), ec))
    throw InputError(src, "key rig_calibration",
                     "file not found: " + c.Resolve(c.rig_calibration).string());

  if (const toml::table* scene = r.Table("scene")) {
    TableReader sr(*scene, "scene", src);
    SceneLayers& s = c.scene;
    s.floor_z = sr.Number("floor_z", 0.0);
    s.light_direction = sr.Vec3("light_direction", Eigen::Vector3d::Zero());
    const auto furniture = sr.Tables("furniture");
    for (std::size_t i = 0; i < furniture.size(); ++i)
      s.furniture.push_back(
          ReadBox(*furniture[i], "scene.furniture[" + std::to_string(i) + "]", src));
    if (const toml::table* occ = sr.Table("occluder")) {
      TableReader orr(*occ, "scene.occluder", src);
      s.occluder = orr.String("type", "none");
      const auto boxes = orr.Tables("boxes");
      for (std::size_t i = 0; i < boxes.size(); ++i)
        s.occluder_boxes.push_back(
            ReadBox(*boxes[i], "scene.occluder.boxes[" + std::to_string(i) + "]", src));
      orr.Finish();
    }
    if (const toml::table* dyn = sr.Table("dynamic")) {
      TableReader dr(*dyn, "scene.dynamic", src);
      DynamicObject& d = s.dynamic;
      d.type = dr.String("type", "none");
      if (d.type == "door") {
        d.hinge = dr.Vec3("hinge");
        d.size = dr.Vec3("size");
        d.closed_yaw_deg = dr.Number("closed_yaw_deg", 0.0);
        d.swing_deg = dr.Number("swing_deg");
        d.period_s = dr.Number("period_s");
        if (!(d.period_s > 0)) throw InputError(src, dr.Key("period_s"), "expected > 0");
      } else if (d.type == "box") {
        d.attached_to = dr.String("attached_to");
        if (body::FindPart(d.attached_to) < 0)
          throw InputError(src, dr.Key("attached_to"),
                           "'" + d.attached_to + "' is not a body part name (e.g. HAR)");
        d.offset = dr.Vec3("offset", Eigen::Vector3d::Zero());
        d.size = dr.Vec3("size");
      } else if (d.type != "none") {
        throw InputError(src, dr.Key("type"),
                         "expected \"none\", \"door\" or \"box\", got \"" + d.type + "\"");
      }
      for (int i = 0; i < 3 && d.type != "none"; ++i)
        if (!(d.size[i] > 0)) throw InputError(src, dr.Key("size"), "expected positive sizes");
      dr.Finish();
    }
    if (const toml::table* sp = sr.Table("second_person")) {
      TableReader pr(*sp, "scene.second_person", src);
      s.second_person = pr.Bool("enabled", false);
      s.second_person_motion = pr.String("motion", "");
      pr.Finish();
    }
    sr.Finish();
  }

  const auto subjects = r.Tables("subjects");
  for (std::size_t i = 0; i < subjects.size(); ++i) {
    const std::string prefix = "subjects[" + std::to_string(i) + "]";
    TableReader sr(*subjects[i], prefix, src);
    CaptureSubject sub;
    sub.name = sr.String("name", "subject");
    if (const toml::node* shape = sr.Get("shape")) {
      if (const auto* file_name = shape->as_string()) {
        sub.shape_file = file_name->get();
        const fs::path p = c.Resolve(sub.shape_file);
        if (!fs::exists(p, ec))
          throw InputError(src, sr.Key("shape"), "shape file not found: " + p.string());
        sub.shape = ReadShapeFile(p);
      } else if (const toml::table* t = shape->as_table()) {
        TableReader tr(*t, prefix + ".shape", src);
        nlohmann::json j;
        j["lengths_mm"] = tr.Numbers("lengths_mm", tr.Require("lengths_mm"), body::kNumLengths);
        j["slice_scales_mm"] = tr.Numbers("slice_scales_mm", tr.Require("slice_scales_mm"), -1);
        tr.Finish();
        sub.shape = ShapeFromJson(j, src, prefix + ".shape.");
      } else {
        sr.Fail("shape", *shape,
                "expected a shape file name or a table {lengths_mm, slice_scales_mm}");
      }
    }
    if (const toml::table* ip = sr.Table("initial_pose")) {
      TableReader pr(*ip, prefix + ".initial_pose", src);
      sub.initial_set = pr.String("set");
      const body::ParameterSet* set = nullptr;
      try {
        set = &body::ParameterSet::Get(sub.initial_set);
      } catch (const InputError&) {
        throw InputError(
            src, pr.Key("set"),
            "unknown parameter set '" + sub.initial_set + "' (raw, full, tracking, upright)");
      }
      const auto values = pr.Numbers("values", pr.Require("values"), set->size());
      sub.initial_values = Eigen::Map<const Eigen::VectorXd>(values.data(), values.size());
      if (const toml::node* names = pr.Get("parameters")) {
        const auto list = pr.Strings("parameters", *names);
        if (static_cast<int>(list.size()) != set->size())
          pr.Fail("parameters", *names,
                  "expected the " + std::to_string(set->size()) + " parameter names of set '" +
                      sub.initial_set + "'");
        for (int k = 0; k < set->size(); ++k)
          if (list[k] != set->parameter(k).name)
            pr.Fail("parameters", *names,
                    "entry " + std::to_string(k) + " is '" + list[k] + "', expected '" +
                        set->parameter(k).name + "' (the order of set '" + sub.initial_set + "')");
      }
      pr.Finish();
    }
    sr.Finish();
    c.subjects.push_back(std::move(sub));
  }

  if (const toml::table* gt = r.Table("groundtruth")) {
    TableReader gr(*gt, "groundtruth", src);
    c.groundtruth.joints = gr.String("joints", "");
    c.groundtruth.motion = gr.String("motion", "");
    c.groundtruth.shape = gr.String("shape", "");
    c.groundtruth.notes = gr.String("notes", "");
    gr.Finish();
  }
  r.Finish();
  return c;
}

// ---- validation -----------------------------------------------------------------------------

namespace {

// Checks one stream of one camera: `count` frames exist from pattern number `pattern_first`
// (image files) or video frame index `video_first` (videos; `decoded`: the video's known decoded
// frame count, 0 to count it), and have the capture's size.
void CheckStream(const Capture& c, const CaptureCamera& cam, const std::string& key,
                 const std::string& source, int pattern_first, int video_first, int count,
                 int decoded, const ValidateOptions& o) {
  const std::string toml = (c.root / "capture.toml").string();
  const std::string where = "camera " + cam.name + ", key " + key;
  auto check_size = [&](const cv::Size& size, const std::string& file) {
    if (size.width != c.width || size.height != c.height)
      throw InputError(file, where,
                       "image is " + std::to_string(size.width) + "x" +
                           std::to_string(size.height) + " but the calibration (image_size) is " +
                           std::to_string(c.width) + "x" + std::to_string(c.height));
  };
  if (IsFramePattern(source)) {
    if (pattern_first < 0)
      throw InputError(toml, where,
                       "frame_offset " + std::to_string(cam.frame_offset) +
                           " makes the first image number negative (" +
                           std::to_string(pattern_first) + ")");
    if (o.check_frames) {
      int missing = 0;
      std::string first_missing;
      for (int f = pattern_first; f < pattern_first + count; ++f) {
        const fs::path p = c.Resolve(FormatFramePath(source, f));
        std::error_code ec;
        if (!fs::is_regular_file(p, ec)) {
          if (missing++ == 0) first_missing = p.string() + " (frame " + std::to_string(f) + ")";
        }
      }
      if (missing > 0)
        throw InputError(toml, where,
                         std::to_string(missing) + " of " + std::to_string(count) +
                             " frames missing, the first is " + first_missing);
    }
    if (o.check_image_size) {
      for (int f : {pattern_first, pattern_first + count - 1}) {
        const fs::path p = c.Resolve(FormatFramePath(source, f));
        const cv::Mat img = ReadImageFile(p, where);
        if (img.empty()) throw InputError(p.string(), where, "cannot decode the image");
        check_size(img.size(), p.string());
      }
    }
    return;
  }
  const fs::path p = c.Resolve(source);
  std::error_code ec;
  if (!fs::is_regular_file(p, ec))
    throw InputError(toml, where, "video file not found: " + p.string());
  if (video_first < 0)
    throw InputError(toml, where,
                     "frame_offset " + std::to_string(cam.frame_offset) + " puts capture frame " +
                         std::to_string(c.first_frame) +
                         " before the video's first frame (a video needs frame_offset >= 0)");
  cv::VideoCapture video(p.string());
  if (!video.isOpened()) throw InputError(p.string(), where, "cannot open the video");
  if (o.check_frames) {
    // The header's count is not trusted: some AVI headers count frames that do not decode.
    const bool counted = decoded <= 0;
    const int n = counted ? CountVideoFrames(p) : decoded;
    if (n < video_first + count) {
      const long long header = static_cast<long long>(video.get(cv::CAP_PROP_FRAME_COUNT));
      std::string what = "the video decodes to " + std::to_string(n) + " frames";
      if (header != n) what += " (its header says " + std::to_string(header) + ")";
      if (!counted) what += " according to " + key + "_decoded_frames";
      what += ", but the capture needs its frames " + std::to_string(video_first) + ".." +
              std::to_string(video_first + count - 1) + " (" + std::to_string(count) + " frames";
      if (video_first > 0) what += " from frame_offset " + std::to_string(video_first);
      what += ")";
      const int fits = n - video_first;
      if (key == "background")
        what += fits > 0 ? ": set background_frames to at most " + std::to_string(fits) : "";
      else
        what += fits > 0 ? ": set frames.count to at most " + std::to_string(fits) : "";
      throw InputError(p.string(), where, what);
    }
  }
  if (o.check_image_size)
    check_size(cv::Size(static_cast<int>(video.get(cv::CAP_PROP_FRAME_WIDTH)),
                        static_cast<int>(video.get(cv::CAP_PROP_FRAME_HEIGHT))),
               p.string());
}

}  // namespace

void ValidateCapture(const Capture& c, const ValidateOptions& o) {
  const std::string toml = (c.root / "capture.toml").string();
  if (c.cameras.empty()) throw InputError(toml, "key cameras", "the capture has no cameras");
  if (c.rig.size() != c.cameras.size())
    throw InputError(toml, "key cameras", "calibrations not loaded for every camera");
  std::set<std::string> seen;
  for (const std::string& name : o.cameras) {
    if (c.FindCamera(name) < 0) {
      std::string known;
      for (const CaptureCamera& cam : c.cameras) known += (known.empty() ? "" : ", ") + cam.name;
      throw InputError(o.cameras_source, "camera " + name,
                       "not in the capture " + toml + " (cameras: " + known + ")");
    }
    if (!seen.insert(name).second)
      throw InputError(o.cameras_source, "camera " + name, "named twice");
  }
  for (std::size_t i = 0; i < c.cameras.size(); ++i) {
    if (c.rig[i].width() != c.width || c.rig[i].height() != c.height)
      throw InputError(toml, "camera " + c.cameras[i].name + ", key calibration",
                       "calibration size differs from image_size");
  }
  if (o.require_initial_pose) {
    if (c.subjects.empty())
      throw InputError(toml, "key subjects",
                       "no [[subjects]]: tracking needs a subject with an initial pose");
    for (std::size_t i = 0; i < c.subjects.size(); ++i)
      if (c.subjects[i].initial_set.empty() || c.subjects[i].initial_values.size() == 0)
        throw InputError(toml, "key subjects[" + std::to_string(i) + "].initial_pose",
                         "missing: tracking needs the pose of the first frame "
                         "([subjects.initial_pose] set and values)");
  }
  for (const CaptureCamera& cam : c.cameras) {
    if (!o.cameras.empty() &&
        std::find(o.cameras.begin(), o.cameras.end(), cam.name) == o.cameras.end())
      continue;
    CheckStream(c, cam, "images", cam.images, c.first_frame + cam.frame_offset, cam.frame_offset,
                c.frame_count, cam.images_decoded_frames, o);
    if (!o.check_optional) continue;
    if (!cam.silhouettes.empty())
      CheckStream(c, cam, "silhouettes", cam.silhouettes, c.first_frame, 0, c.frame_count, 0, o);
    if (!cam.labels.empty())
      CheckStream(c, cam, "labels", cam.labels, c.first_frame, 0, c.frame_count, 0, o);
    if (!cam.background.empty())
      CheckStream(c, cam, "background", cam.background, 0, 0, cam.background_frames,
                  cam.background_decoded_frames, o);
  }
}

int CountVideoFrames(const fs::path& video) {
  cv::VideoCapture v(video.string(), cv::CAP_FFMPEG);
  if (!v.isOpened())
    throw InputError(video.string(), "",
                     "cannot open the video (not a video file, or a codec OpenCV cannot decode)");
  int n = 0;
  while (v.grab()) ++n;
  return n;
}

// ---- frame sources ---------------------------------------------------------------------------

namespace {

class CaptureFrameSource : public FrameSource {
 public:
  CaptureFrameSource(const Capture& c, CaptureStream stream) : root_(c.root) {
    const char* key = stream == CaptureStream::kImages        ? "images"
                      : stream == CaptureStream::kSilhouettes ? "silhouettes"
                      : stream == CaptureStream::kLabels      ? "labels"
                                                              : "background";
    first_ = stream == CaptureStream::kBackground ? 0 : c.first_frame;
    for (const CaptureCamera& cam : c.cameras) {
      Stream s;
      s.source = stream == CaptureStream::kImages        ? cam.images
                 : stream == CaptureStream::kSilhouettes ? cam.silhouettes
                 : stream == CaptureStream::kLabels      ? cam.labels
                                                         : cam.background;
      if (s.source.empty())
        throw InputError((c.root / "capture.toml").string(), "camera " + cam.name,
                         std::string("has no ") + key + " source");
      s.pattern = IsFramePattern(s.source);
      s.camera = cam.name;
      if (stream == CaptureStream::kImages) {
        s.offset = cam.frame_offset;
        s.decoded = cam.images_decoded_frames;
      } else if (stream == CaptureStream::kBackground) {
        s.decoded = cam.background_decoded_frames;
      }
      streams_.push_back(std::move(s));
    }
  }

  int num_cameras() const override { return static_cast<int>(streams_.size()); }

  cv::Mat Read(int frame, int camera) override {
    UMBRA_CHECK(camera >= 0 && camera < num_cameras(), "camera index out of range");
    Stream& s = streams_[camera];
    if (s.pattern) {
      const fs::path p = Resolve(FormatFramePath(s.source, frame + s.offset));
      const std::string where = "camera " + s.camera + ", frame " + std::to_string(frame);
      cv::Mat img = ReadImageFile(p, where);
      if (img.empty()) throw InputError(p.string(), where, "missing or not a readable image");
      return img;
    }
    const fs::path p = Resolve(s.source);
    if (!s.video) {
      s.video = std::make_unique<cv::VideoCapture>(p.string());
      if (!s.video->isOpened())
        throw InputError(p.string(), "camera " + s.camera, "cannot open the video");
      s.next = 0;
    }
    const int index = frame - first_ + s.offset;
    const std::string where = "camera " + s.camera + ", frame " + std::to_string(frame) +
                              " (video frame " + std::to_string(index) + ")";
    if (index < 0) throw InputError(p.string(), where, "before the video's first frame");
    if (s.decoded > 0 && index >= s.decoded)
      throw InputError(
          p.string(), where,
          "beyond the video's end: it decodes to " + std::to_string(s.decoded) + " frames");
    if (index != s.next) s.video->set(cv::CAP_PROP_POS_FRAMES, index);
    cv::Mat img;
    if (!s.video->read(img) || img.empty())
      throw InputError(
          p.string(), where,
          "cannot decode this frame (the file ends or is damaged here; its header "
          "says " +
              std::to_string(static_cast<long long>(s.video->get(cv::CAP_PROP_FRAME_COUNT))) +
              " frames)");
    s.next = index + 1;
    return img;
  }

 private:
  struct Stream {
    std::string source;
    std::string camera;
    bool pattern = false;
    int offset = 0;   // frame_offset (images only)
    int decoded = 0;  // known decoded frame count of a video, 0 if not known
    std::unique_ptr<cv::VideoCapture> video;
    int next = 0;
  };
  fs::path Resolve(const std::string& rel) const {
    const fs::path p(rel);
    return p.is_absolute() ? p : root_ / p;
  }
  fs::path root_;
  int first_ = 0;
  std::vector<Stream> streams_;
};

}  // namespace

std::unique_ptr<FrameSource> OpenFrameSource(const Capture& capture, CaptureStream stream) {
  return std::make_unique<CaptureFrameSource>(capture, stream);
}

}  // namespace umbra::io
