#include "umbra/camera/calibration_io.h"

#include <toml++/toml.h>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iterator>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <sstream>
#include <string_view>
#include <utility>
#include <vector>

#include "umbra/util/atomic_file.h"
#include "umbra/util/error.h"
#include "umbra/util/toml_file.h"

namespace umbra::camera {
namespace {

namespace fs = std::filesystem;

constexpr double kMetresToMm = 1000.0;
// Rotation matrices in files are often printed with ~6 decimals (EasyMocap's Rot_); accept that
// and snap to the nearest rotation, but reject anything that is not meant to be one.
constexpr double kRotationFileTolerance = 1e-4;

std::string Key(const std::string& key) { return "key " + key; }

std::string Num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

std::string Shape(int rows, int cols) { return std::to_string(rows) + "x" + std::to_string(cols); }

// A dense row-major matrix of doubles read from a file, with its shape.
struct Matrix {
  int rows = 0;
  int cols = 0;
  std::vector<double> v;

  double operator()(int r, int c) const { return v[static_cast<size_t>(r * cols + c)]; }
  bool IsVector() const { return rows == 1 || cols == 1; }
  int size() const { return rows * cols; }
};

// ---- checks shared by all formats ---------------------------------------------------------------

void CheckFinite(const Matrix& m, const std::string& src, const std::string& key) {
  for (double x : m.v) {
    if (!std::isfinite(x)) throw InputError(src, Key(key), "contains a non-finite number");
    // Beyond this no camera quantity (pixels, mm, distortion) means anything; it only overflows.
    if (std::abs(x) > 1e9)
      throw InputError(src, Key(key), "contains " + Num(x) + ", expected numbers within +-1e9");
  }
}

Eigen::Matrix3d CameraMatrixFrom(const Matrix& m, const std::string& src, const std::string& key) {
  if (m.rows != 3 || m.cols != 3) {
    throw InputError(src, Key(key), "expected a 3x3 camera matrix, got " + Shape(m.rows, m.cols));
  }
  CheckFinite(m, src, key);
  Eigen::Matrix3d k;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) k(r, c) = m(r, c);
  }
  if (!(k(0, 0) > 0.0) || !(k(1, 1) > 0.0)) {
    throw InputError(
        src, Key(key),
        "focal lengths must be positive, got fx = " + Num(k(0, 0)) + ", fy = " + Num(k(1, 1)));
  }
  // A focal length below a pixel (1e-300, say) or above 1e7 pixels is no lens.
  if (k(0, 0) < 1 || k(1, 1) < 1 || k(0, 0) > 1e7 || k(1, 1) > 1e7) {
    throw InputError(src, Key(key),
                     "expected focal lengths from 1 to 1e7 pixels, got fx = " + Num(k(0, 0)) +
                         ", fy = " + Num(k(1, 1)));
  }
  // OpenCV's projection ignores skew and the bottom row, so a file with them means something
  // this model (and OpenCV) cannot reproduce.
  if (k(0, 1) != 0.0 || k(1, 0) != 0.0 || k(2, 0) != 0.0 || k(2, 1) != 0.0 || k(2, 2) != 1.0) {
    throw InputError(src, Key(key), "expected [fx 0 cx; 0 fy cy; 0 0 1] (no skew)");
  }
  return k;
}

Distortion DistortionFrom(const std::vector<double>& d, const std::string& src,
                          const std::string& key) {
  const size_t n = d.size();
  if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14) {
    throw InputError(
        src, Key(key),
        "expected 4 or 5 distortion coefficients (k1 k2 p1 p2 [k3]), got " + std::to_string(n));
  }
  for (double x : d) {
    if (!std::isfinite(x)) throw InputError(src, Key(key), "contains a non-finite number");
  }
  for (size_t i = 5; i < n; ++i) {
    if (d[i] != 0.0) {
      throw InputError(src, Key(key),
                       "coefficient " + std::to_string(i + 1) +
                           " is not zero: only the 5-coefficient model (k1 k2 p1 p2 k3) is "
                           "supported");
    }
  }
  return Distortion{d[0], d[1], d[2], d[3], n >= 5 ? d[4] : 0.0};
}

Eigen::Matrix3d RodriguesToMatrix(const Eigen::Vector3d& r) {
  cv::Matx33d m;
  cv::Rodrigues(cv::Vec3d(r[0], r[1], r[2]), m);
  Eigen::Matrix3d out;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out(i, j) = m(i, j);
  }
  return out;
}

// A 3x3 from a file that should be a rotation: checked, then snapped to the nearest rotation.
Eigen::Matrix3d RotationMatrixFrom(const Eigen::Matrix3d& m, const std::string& src,
                                   const std::string& key) {
  const double ortho = (m.transpose() * m - Eigen::Matrix3d::Identity()).norm();
  if (!m.allFinite() || ortho > kRotationFileTolerance || m.determinant() < 0.0) {
    throw InputError(src, Key(key),
                     "not a rotation matrix (|R^T R - I| = " + Num(ortho) +
                         ", det = " + Num(m.determinant()) + ")");
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return svd.matrixU() * svd.matrixV().transpose();
}

// A Rodrigues vector (3 elements) or a rotation matrix (3x3).
Eigen::Matrix3d RotationFrom(const Matrix& m, const std::string& src, const std::string& key) {
  CheckFinite(m, src, key);
  if (m.IsVector() && m.size() == 3) return RodriguesToMatrix({m.v[0], m.v[1], m.v[2]});
  if (m.rows == 3 && m.cols == 3) {
    Eigen::Matrix3d r;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) r(i, j) = m(i, j);
    }
    return RotationMatrixFrom(r, src, key);
  }
  throw InputError(src, Key(key),
                   "expected a 3-element Rodrigues vector or a 3x3 rotation matrix, got " +
                       Shape(m.rows, m.cols));
}

Eigen::Vector3d Vector3From(const Matrix& m, const std::string& src, const std::string& key) {
  if (!m.IsVector() || m.size() != 3) {
    throw InputError(src, Key(key), "expected a 3-element vector, got " + Shape(m.rows, m.cols));
  }
  CheckFinite(m, src, key);
  return {m.v[0], m.v[1], m.v[2]};
}

ImageSize ResolveSize(std::optional<int> w, std::optional<int> h, std::optional<ImageSize> given,
                      const std::string& src, const std::string& w_key, const std::string& h_key) {
  if (w.has_value() != h.has_value()) {
    throw InputError(src, Key(w ? h_key : w_key),
                     "missing (" + (w ? w_key : h_key) + " is there; give both or neither)");
  }
  if (w) {
    if (*w <= 0 || *h <= 0) {
      throw InputError(src, Key(w_key), "image size must be positive, got " + Shape(*w, *h));
    }
    if (given && (given->width != *w || given->height != *h)) {
      throw InputError(src, Key(w_key),
                       "the file says " + Shape(*w, *h) + " but the caller expects " +
                           Shape(given->width, given->height));
    }
    return {*w, *h};
  }
  if (!given) {
    throw InputError(src, Key(w_key),
                     "missing, and no image size was given (pass width x height, e.g. the "
                     "videos' frame size)");
  }
  if (given->width <= 0 || given->height <= 0) {
    throw InputError(
        src, Key(w_key),
        "given image size must be positive, got " + Shape(given->width, given->height));
  }
  return *given;
}

void RequireFile(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path.string(), "", "file not found");
  if (fs::is_directory(path, ec)) {
    throw InputError(path.string(), "", "is a directory, expected a file");
  }
}

// Checked up front: OpenCV would also log its own complaint to stderr.
void RequireParentDir(const fs::path& path) {
  const fs::path dir = path.parent_path();
  std::error_code ec;
  if (!dir.empty() && !fs::is_directory(dir, ec)) {
    throw InputError(path.string(), "",
                     "cannot write: directory " + dir.string() + " does not exist");
  }
}

// ---- OpenCV FileStorage -------------------------------------------------------------------------

// OpenCV's XML parser reads through a null pointer when a file ends right after an attribute's
// '=' (found by fuzzing: "<?xml version=", also with trailing blanks), and it reads text as C
// strings, so a NUL byte ends the file early in the same way. Calibration files are small text:
// a file that is large, holds a NUL byte or ends in '=' is refused before OpenCV sees it.
std::string RequireSmallTextFile(const fs::path& path) {
  constexpr std::uintmax_t kMaxBytes = 16u << 20;
  std::error_code ec;
  const std::uintmax_t bytes = fs::file_size(path, ec);
  if (ec) throw InputError(path.string(), "", "cannot be read: " + ec.message());
  if (bytes > kMaxBytes)
    throw InputError(path.string(), "",
                     "is " + std::to_string(bytes) +
                         " bytes; a calibration file is small text "
                         "(at most 16 MB)");
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in && !in.eof()) throw InputError(path.string(), "", "cannot be read");
  if (const size_t nul = text.find('\0'); nul != std::string::npos)
    throw InputError(path.string(), "byte " + std::to_string(nul),
                     "a NUL byte: not a text calibration file (XML/YAML/JSON)");
  const size_t last = text.find_last_not_of(" \t\r\n\f\v");
  if (last != std::string::npos && text[last] == '=')
    throw InputError(path.string(), "byte " + std::to_string(last),
                     "the file ends after '=' (a truncated attribute or value)");
  return text;
}

// Deepest nesting of brackets ('[', '{', outside quoted strings) or of XML elements. OpenCV's
// readers recurse once per level without a limit, so a deep enough file overflows the stack
// (a crash no exception can catch); calibration files nest three levels at most.
int NestingDepth(const std::string& text) {
  int depth = 0, deepest = 0;
  char quote = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quote) {
      if (c == '\\')
        ++i;
      else if (c == quote || c == '\n')
        quote = 0;  // OpenCV ends a string at the line's end
      continue;
    }
    if (c == '"')
      quote = c;
    else if (c == '[' || c == '{')
      deepest = std::max(deepest, ++depth);
    else if (c == ']' || c == '}')
      depth = std::max(0, depth - 1);
    else if (c == '<' && i + 1 < text.size()) {
      const char next = text[i + 1];
      if (next == '/') {
        depth = std::max(0, depth - 1);
      } else if (std::isalpha(static_cast<unsigned char>(next)) || next == '_') {
        const size_t close = text.find('>', i);
        if (close == std::string::npos || text[close - 1] != '/')
          deepest = std::max(deepest, ++depth);
      }
    }
  }
  return deepest;
}

bool IsBlankOrComment(std::string_view line) {
  const size_t first = line.find_first_not_of(" \t\r");
  return first == std::string_view::npos || line[first] == '#';
}

// OpenCV 4.6's YAML reader loops without end when the top level of a document ends before the
// file does and a '-' comes next (found by fuzzing: a top level that is indented, or a flow, or
// followed by more after the end marker '...'). A calibration is one document whose top level is
// a mapping of keys at column 0 (as OpenCV writes it); only that is passed on.
void RequireOneBlockDocument(const std::string& text, const fs::path& path) {
  enum class State { kPreamble, kBody, kEnded } state = State::kPreamble;
  size_t start = 0;
  for (int line_no = 1; start <= text.size(); ++line_no) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string_view line(text.data() + start, end - start);
    start = end + 1;
    const std::string where = "line " + std::to_string(line_no);
    if (IsBlankOrComment(line)) continue;
    switch (state) {
      case State::kPreamble:
        if (line.front() == '%') continue;  // a directive, %YAML:1.0
        if (line.substr(0, 3) == "---") {
          if (!IsBlankOrComment(line.substr(3)))
            throw InputError(path.string(), where,
                             "content on the document-start line '---'; the keys of a "
                             "calibration begin on the next line, at column 0");
          continue;
        }
        if (line.front() == ' ' || line.front() == '\t')
          throw InputError(path.string(), where,
                           "the top level of the YAML document is indented; a calibration's "
                           "keys start at column 0");
        if (std::string_view("[{-\"'!&*?|>").find(line.front()) != std::string_view::npos)
          throw InputError(path.string(), where,
                           "the top level of the YAML document is not a mapping of keys "
                           "(key: value at column 0)");
        state = State::kBody;
        break;
      case State::kBody:
        if (line.substr(0, 3) == "...") state = State::kEnded;
        break;
      case State::kEnded:
        throw InputError(path.string(), where,
                         "content after the end of the YAML document ('...'); a calibration "
                         "file holds one document");
    }
  }
}

cv::FileStorage OpenRead(const fs::path& path) {
  RequireFile(path);
  const std::string text = RequireSmallTextFile(path);
  constexpr int kMaxNesting = 32;
  if (const int depth = NestingDepth(text); depth > kMaxNesting)
    throw InputError(path.string(), "",
                     "nests " + std::to_string(depth) + " levels deep; a calibration file nests " +
                         "a few (at most " + std::to_string(kMaxNesting) + ")");
  // OpenCV picks the format from the first characters: '<' XML, '{' JSON, anything else YAML.
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text[first] != '<' && text[first] != '{')
    RequireOneBlockDocument(text, path);
  cv::FileStorage file;
  try {
    file.open(path.string(), cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    throw InputError(path.string(), "", "not an OpenCV FileStorage file (XML/YAML/JSON): " + e.err);
  } catch (const std::exception& e) {
    // OpenCV's parsers also let standard exceptions through: a malformed YAML scalar asked
    // std::string for an impossible length (found by fuzzing).
    throw InputError(path.string(), "",
                     std::string("not an OpenCV FileStorage file (XML/YAML/JSON): ") + e.what());
  }
  if (!file.isOpened() || !file.root().isMap()) {
    throw InputError(path.string(), "", "not an OpenCV FileStorage file (XML/YAML/JSON)");
  }
  return file;
}

// A FileStorage that writes to memory in the format of the path's extension; SaveWritten then
// writes its text to the path atomically (never a half-written calibration after a kill).
cv::FileStorage OpenWrite(const fs::path& path) {
  const std::string ext = path.extension().string();
  if (ext != ".xml" && ext != ".yml" && ext != ".yaml" && ext != ".json") {
    throw InputError(path.string(), "",
                     "unknown extension '" + ext + "': use .xml, .yml, .yaml or .json");
  }
  RequireParentDir(path);
  cv::FileStorage file;
  try {
    // With MEMORY the name only chooses the format, by its extension.
    file.open(path.filename().string(), cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  } catch (const cv::Exception& e) {
    throw InputError(path.string(), "", "cannot write: " + e.err);
  }
  if (!file.isOpened()) throw InputError(path.string(), "", "cannot open for writing");
  return file;
}

void SaveWritten(const fs::path& path, cv::FileStorage& file) {
  std::string text;
  try {
    text = file.releaseAndGetString();
  } catch (const cv::Exception& e) {
    throw InputError(path.string(), "", "cannot write: " + e.err);
  }
  WriteFileAtomically(path, text);
}

bool IsNumber(const cv::FileNode& n) { return n.isInt() || n.isReal(); }

// An opencv-matrix map, a flat list of numbers (1xN), a list of rows, or a single number.
Matrix ReadMatrix(const cv::FileNode& node, const std::string& src, const std::string& key) {
  if (node.empty()) throw InputError(src, Key(key), "missing");
  Matrix out;
  if (node.isMap()) {
    // OpenCV allocates rows x cols before it reads the data: a header that claims billions of
    // elements must be refused first (found by fuzzing). Calibration matrices are at most 4x4
    // (distortion: up to 14 coefficients).
    constexpr int kMaxElements = 64;
    const cv::FileNode rows = node["rows"], cols = node["cols"];
    if (!rows.isInt() || !cols.isInt())
      throw InputError(src, Key(key),
                       "expected an opencv-matrix whose rows and cols are whole numbers");
    if ((static_cast<int>(rows) < 0 || static_cast<int>(cols) < 0 ||
         static_cast<double>(static_cast<int>(rows)) * static_cast<int>(cols) > kMaxElements))
      throw InputError(src, Key(key),
                       "expected a calibration matrix of at most " + std::to_string(kMaxElements) +
                           " elements, not " + std::to_string(static_cast<int>(rows)) + " x " +
                           std::to_string(static_cast<int>(cols)));
    cv::Mat m;
    try {
      node >> m;
    } catch (const cv::Exception& e) {
      throw InputError(src, Key(key), "expected an opencv-matrix (rows, cols, dt, data): " + e.err);
    } catch (const std::exception& e) {
      throw InputError(
          src, Key(key),
          std::string("expected an opencv-matrix (rows, cols, dt, data): ") + e.what());
    }
    if (m.empty() || m.dims != 2) {
      throw InputError(src, Key(key), "expected an opencv-matrix (rows, cols, dt, data)");
    }
    if (m.channels() != 1) throw InputError(src, Key(key), "expected a single-channel matrix");
    cv::Mat d;
    m.convertTo(d, CV_64F);
    out.rows = d.rows;
    out.cols = d.cols;
    out.v.assign(d.begin<double>(), d.end<double>());
    return out;
  }
  if (IsNumber(node)) return Matrix{1, 1, {static_cast<double>(node)}};
  if (!node.isSeq()) throw InputError(src, Key(key), "expected a matrix, got a string");
  // A list: of numbers (one row) or of equally long lists of numbers (rows).
  const int n = static_cast<int>(node.size());
  const bool of_rows = n > 0 && node[0].isSeq();
  auto number = [&](const cv::FileNode& e, const std::string& at) {
    if (!IsNumber(e)) throw InputError(src, Key(key + at), "expected a number");
    return static_cast<double>(e);
  };
  for (int i = 0; i < n; ++i) {
    const std::string at = "[" + std::to_string(i) + "]";
    if (!of_rows) {
      out.v.push_back(number(node[i], at));
      continue;
    }
    const cv::FileNode row = node[i];
    if (!row.isSeq()) throw InputError(src, Key(key + at), "expected a row (a list of numbers)");
    const int cols = static_cast<int>(row.size());
    if (i > 0 && cols != out.cols) throw InputError(src, Key(key), "rows of different lengths");
    out.cols = cols;
    for (int j = 0; j < cols; ++j)
      out.v.push_back(number(row[j], at + "[" + std::to_string(j) + "]"));
  }
  out.rows = of_rows ? n : 1;
  if (!of_rows) out.cols = n;
  if (out.v.empty()) throw InputError(src, Key(key), "empty matrix");
  return out;
}

std::optional<int> ReadOptionalInt(const cv::FileNode& node, const std::string& src,
                                   const std::string& key) {
  if (node.empty()) return std::nullopt;
  if (node.isInt()) return static_cast<int>(node);
  if (node.isReal()) {
    const double v = static_cast<double>(node);
    if (v == std::floor(v) && std::abs(v) < 1e9) return static_cast<int>(v);
  }
  throw InputError(src, Key(key), "expected an integer");
}

cv::Mat ToCv(const Eigen::MatrixXd& m) {
  cv::Mat out(static_cast<int>(m.rows()), static_cast<int>(m.cols()), CV_64F);
  for (int r = 0; r < out.rows; ++r) {
    for (int c = 0; c < out.cols; ++c) out.at<double>(r, c) = m(r, c);
  }
  return out;
}

cv::Mat DistortionRow(const Distortion& d) {
  return (cv::Mat_<double>(1, 5) << d.k1, d.k2, d.p1, d.p2, d.k3);
}

struct Spelling {
  const char* camera_matrix;
  const char* distortion;
  const char* rotation;
  const char* translation;
};
constexpr Spelling kConfigSpelling{"camera_matrix", "distortion_coefficients", "rotation_vectors",
                                   "translation_vectors"};
constexpr Spelling kAltSpelling{"CameraMatrix", "DistortionCoeffs", "Rotation", "Translation"};

// ---- EasyMocap ----------------------------------------------------------------------------------

std::vector<std::string> ReadNames(const cv::FileStorage& file, const std::string& src) {
  const cv::FileNode node = file["names"];
  if (node.empty()) throw InputError(src, Key("names"), "missing (the list of camera names)");
  if (!node.isSeq()) throw InputError(src, Key("names"), "expected a list of camera names");
  std::vector<std::string> names;
  for (int i = 0; i < static_cast<int>(node.size()); ++i) {
    const cv::FileNode n = node[i];
    std::string name;
    if (n.isString()) {
      name = static_cast<std::string>(n);
    } else if (n.isInt()) {
      name = std::to_string(static_cast<int>(n));  // an unquoted 1 in YAML
    } else {
      throw InputError(src, Key("names[" + std::to_string(i) + "]"), "expected a camera name");
    }
    if (std::find(names.begin(), names.end(), name) != names.end()) {
      throw InputError(src, Key("names"), "camera " + name + " listed twice");
    }
    names.push_back(name);
  }
  if (names.empty()) throw InputError(src, Key("names"), "empty list of cameras");
  return names;
}

bool ValidKeyName(const std::string& name) {
  if (name.empty()) return false;
  return std::all_of(name.begin(), name.end(),
                     [](unsigned char c) { return std::isalnum(c) || c == '_' || c == '-'; });
}

// ---- Pose2Sim (toml) ----------------------------------------------------------------------------

std::string TomlWhere(const std::string& key, const toml::node& n) {
  std::string w = Key(key);
  if (n.source().begin.line > 0) w += ", line " + std::to_string(n.source().begin.line);
  return w;
}

std::string TypeName(const toml::node& n) {
  std::ostringstream s;
  s << n.type();
  return s.str();
}

double TomlNumber(const toml::node& n, const std::string& src, const std::string& key) {
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  if (const auto* f = n.as_floating_point()) {
    if (!std::isfinite(f->get())) throw InputError(src, TomlWhere(key, n), "not finite");
    return f->get();
  }
  throw InputError(src, TomlWhere(key, n), "expected a number, got a " + TypeName(n));
}

std::vector<double> TomlNumbers(const toml::node& n, const std::string& src, const std::string& key,
                                const std::vector<size_t>& sizes, const std::string& what) {
  const toml::array* a = n.as_array();
  if (a == nullptr) {
    throw InputError(src, TomlWhere(key, n), "expected " + what + ", got a " + TypeName(n));
  }
  if (std::find(sizes.begin(), sizes.end(), a->size()) == sizes.end()) {
    throw InputError(src, TomlWhere(key, n),
                     "expected " + what + ", got " + std::to_string(a->size()) + " entries");
  }
  std::vector<double> out;
  for (size_t i = 0; i < a->size(); ++i) {
    out.push_back(TomlNumber(*a->get(i), src, key + "[" + std::to_string(i) + "]"));
  }
  return out;
}

const toml::node& TomlRequire(const toml::table& t, const std::string& section,
                              const std::string& field, const std::string& src) {
  const toml::node* n = t.get(field);
  if (n == nullptr) {
    std::string where = Key(section + "." + field);
    if (t.source().begin.line > 0) {
      where += " (table at line " + std::to_string(t.source().begin.line) + ")";
    }
    throw InputError(src, where, "missing");
  }
  return *n;
}

Camera ReadPose2SimCamera(const toml::table& t, const std::string& section,
                          const std::string& src) {
  auto path = [&](const char* field) { return section + "." + field; };
  std::string name = section;
  if (const toml::node* n = t.get("name")) {
    const auto* s = n->as_string();
    if (s == nullptr || s->get().empty()) {
      throw InputError(src, TomlWhere(path("name"), *n), "expected a non-empty string");
    }
    name = s->get();
  }
  if (const toml::node* n = t.get("fisheye")) {
    const auto* b = n->as_boolean();
    if (b == nullptr) throw InputError(src, TomlWhere(path("fisheye"), *n), "expected true/false");
    if (b->get()) {
      throw InputError(src, TomlWhere(path("fisheye"), *n),
                       "fisheye cameras are not supported (pinhole + OpenCV distortion only)");
    }
  }

  const toml::node& size_node = TomlRequire(t, section, "size", src);
  const std::vector<double> size =
      TomlNumbers(size_node, src, path("size"), {2}, "[width, height]");
  for (double v : size) {
    if (!(v > 0.0) || v != std::floor(v) || v > 1e6) {
      throw InputError(src, TomlWhere(path("size"), size_node),
                       "expected positive whole numbers of pixels, got " + Num(v));
    }
  }

  const toml::node& m_node = TomlRequire(t, section, "matrix", src);
  const toml::array* rows = m_node.as_array();
  if (rows == nullptr || rows->size() != 3) {
    throw InputError(src, TomlWhere(path("matrix"), m_node),
                     "expected a 3x3 matrix [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]");
  }
  Matrix k{3, 3, {}};
  for (size_t r = 0; r < 3; ++r) {
    const std::vector<double> row =
        TomlNumbers(*rows->get(r), src, path("matrix") + "[" + std::to_string(r) + "]", {3},
                    "a row of 3 numbers");
    k.v.insert(k.v.end(), row.begin(), row.end());
  }

  const std::vector<double> dist =
      TomlNumbers(TomlRequire(t, section, "distortions", src), src, path("distortions"), {4, 5},
                  "[k1, k2, p1, p2] (optionally k3)");

  const toml::node& r_node = TomlRequire(t, section, "rotation", src);
  if (const toml::array* a = r_node.as_array();
      a != nullptr && !a->empty() && a->get(0)->is_array()) {
    throw InputError(src, TomlWhere(path("rotation"), r_node),
                     "moving cameras (one rotation per frame) are not supported");
  }
  const std::vector<double> rvec =
      TomlNumbers(r_node, src, path("rotation"), {3}, "a Rodrigues vector [rx, ry, rz]");
  const std::vector<double> tvec = TomlNumbers(TomlRequire(t, section, "translation", src), src,
                                               path("translation"), {3}, "[x, y, z] in metres");

  const Eigen::Matrix3d kmat = CameraMatrixFrom(k, src, path("matrix"));
  return Camera(std::move(name), static_cast<int>(size[0]), static_cast<int>(size[1]), kmat,
                DistortionFrom(dist, src, path("distortions")),
                RodriguesToMatrix({rvec[0], rvec[1], rvec[2]}),
                kMetresToMm * Eigen::Vector3d(tvec[0], tvec[1], tvec[2]));
}

}  // namespace

// ---- ReadRig helpers ----------------------------------------------------------------------------

bool NaturalLess(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) &&
        std::isdigit(static_cast<unsigned char>(b[j]))) {
      size_t ie = i, je = j;
      while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
      while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
      std::string da = a.substr(i, ie - i), db = b.substr(j, je - j);
      da.erase(0, std::min(da.find_first_not_of('0'), da.size()));
      db.erase(0, std::min(db.find_first_not_of('0'), db.size()));
      if (da.size() != db.size()) return da.size() < db.size();
      if (da != db) return da < db;
      i = ie;
      j = je;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  if ((a.size() - i) != (b.size() - j)) return (a.size() - i) < (b.size() - j);
  return a < b;
}

namespace {

fs::path SwapInFileName(const fs::path& p, const std::string& from, const std::string& to) {
  std::string name = p.filename().string();
  const size_t at = name.find(from);
  if (at == std::string::npos) return p.parent_path() / (to + p.extension().string());
  name.replace(at, from.size(), to);
  return p.parent_path() / name;
}

}  // namespace

// ---- public API ---------------------------------------------------------------------------------

Camera ReadOpenCvCalibration(const fs::path& path, std::optional<ImageSize> image_size,
                             const std::string& name) {
  const std::string src = path.string();
  const cv::FileStorage file = OpenRead(path);
  const bool alt =
      file[kConfigSpelling.camera_matrix].empty() && !file[kAltSpelling.camera_matrix].empty();
  const Spelling& sp = alt ? kAltSpelling : kConfigSpelling;
  if (file[sp.camera_matrix].empty()) {
    throw InputError(src, Key(sp.camera_matrix),
                     "missing (nor CameraMatrix): not an OpenCV camera calibration");
  }
  const Eigen::Matrix3d k = CameraMatrixFrom(
      ReadMatrix(file[sp.camera_matrix], src, sp.camera_matrix), src, sp.camera_matrix);
  const Matrix dist_m = ReadMatrix(file[sp.distortion], src, sp.distortion);
  if (!dist_m.IsVector()) {
    throw InputError(src, Key(sp.distortion),
                     "expected a 1xN or Nx1 vector, got " + Shape(dist_m.rows, dist_m.cols));
  }
  const Distortion dist = DistortionFrom(dist_m.v, src, sp.distortion);
  const Eigen::Matrix3d r =
      RotationFrom(ReadMatrix(file[sp.rotation], src, sp.rotation), src, sp.rotation);
  const Eigen::Vector3d t =
      Vector3From(ReadMatrix(file[sp.translation], src, sp.translation), src, sp.translation);
  const ImageSize size = ResolveSize(ReadOptionalInt(file["image_width"], src, "image_width"),
                                     ReadOptionalInt(file["image_height"], src, "image_height"),
                                     image_size, src, "image_width", "image_height");
  std::string cam_name = name;
  if (cam_name.empty()) {
    const cv::FileNode n = file["camera_name"];
    if (!n.empty() && !n.isString()) throw InputError(src, Key("camera_name"), "expected a string");
    cam_name = n.empty() ? std::string() : static_cast<std::string>(n);
  }
  if (cam_name.empty()) cam_name = path.stem().string();
  return Camera(std::move(cam_name), size.width, size.height, k, dist, r, t);
}

void WriteOpenCvCalibration(const fs::path& path, const Camera& camera) {
  cv::FileStorage file = OpenWrite(path);
  file << "camera_name" << camera.name();
  file << "image_width" << camera.width();
  file << "image_height" << camera.height();
  file << "camera_matrix" << ToCv(camera.CameraMatrix());
  file << "distortion_coefficients" << DistortionRow(camera.distortion());
  file << "rotation_vectors" << ToCv(camera.RotationVector());
  file << "translation_vectors" << ToCv(camera.translation());
  SaveWritten(path, file);
}

Rig ReadEasyMocap(const fs::path& intri_path, const fs::path& extri_path,
                  std::optional<ImageSize> image_size) {
  const std::string isrc = intri_path.string();
  const std::string esrc = extri_path.string();
  const cv::FileStorage intri = OpenRead(intri_path);
  const cv::FileStorage extri = OpenRead(extri_path);
  Rig rig;
  for (const std::string& n : ReadNames(intri, isrc)) {
    const std::string k_key = "K_" + n;
    const Eigen::Matrix3d k = CameraMatrixFrom(ReadMatrix(intri[k_key], isrc, k_key), isrc, k_key);
    std::string d_key = "dist_" + n;
    if (intri[d_key].empty() && !intri["D_" + n].empty()) d_key = "D_" + n;
    const Matrix dist_m = ReadMatrix(intri[d_key], isrc, d_key);
    if (!dist_m.IsVector()) {
      throw InputError(isrc, Key(d_key),
                       "expected a 1xN or Nx1 vector, got " + Shape(dist_m.rows, dist_m.cols));
    }
    const Distortion dist = DistortionFrom(dist_m.v, isrc, d_key);
    const ImageSize size = ResolveSize(ReadOptionalInt(intri["W_" + n], isrc, "W_" + n),
                                       ReadOptionalInt(intri["H_" + n], isrc, "H_" + n), image_size,
                                       isrc, "W_" + n, "H_" + n);

    const std::string r_key = "R_" + n, rot_key = "Rot_" + n, t_key = "T_" + n;
    const bool has_r = !extri[r_key].empty(), has_rot = !extri[rot_key].empty();
    if (!has_r && !has_rot) throw InputError(esrc, Key(r_key), "missing (and no " + rot_key + ")");
    Eigen::Matrix3d r;
    if (has_r) {
      const Matrix rm = ReadMatrix(extri[r_key], esrc, r_key);
      if (!rm.IsVector() || rm.size() != 3) {
        throw InputError(esrc, Key(r_key),
                         "expected a 3x1 Rodrigues vector, got " + Shape(rm.rows, rm.cols));
      }
      r = RotationFrom(rm, esrc, r_key);
    }
    if (has_rot) {
      const Matrix rm = ReadMatrix(extri[rot_key], esrc, rot_key);
      if (rm.rows != 3 || rm.cols != 3) {
        throw InputError(esrc, Key(rot_key),
                         "expected a 3x3 rotation matrix, got " + Shape(rm.rows, rm.cols));
      }
      const Eigen::Matrix3d rot = RotationFrom(rm, esrc, rot_key);
      if (!has_r) {
        r = rot;
      } else if ((rot - r).norm() > kRotationFileTolerance) {
        throw InputError(esrc, Key(rot_key), "disagrees with " + r_key);
      }
    }
    const Eigen::Vector3d t_m = Vector3From(ReadMatrix(extri[t_key], esrc, t_key), esrc, t_key);
    rig.Add(Camera(n, size.width, size.height, k, dist, r, kMetresToMm * t_m));
  }
  return rig;
}

void WriteEasyMocap(const fs::path& intri_path, const fs::path& extri_path, const Rig& rig) {
  for (const Camera& c : rig) {
    if (!ValidKeyName(c.name())) {
      throw InputError(intri_path.string(), "camera " + c.name(),
                       "EasyMocap camera names may hold only letters, digits, '-' and '_'");
    }
  }
  cv::FileStorage intri = OpenWrite(intri_path);
  cv::FileStorage extri = OpenWrite(extri_path);
  for (cv::FileStorage* f : {&intri, &extri}) {
    *f << "names"
       << "[";
    for (const Camera& c : rig) *f << c.name();
    *f << "]";
  }
  for (const Camera& c : rig) {
    const std::string& n = c.name();
    intri << "K_" + n << ToCv(c.CameraMatrix());
    intri << "dist_" + n << DistortionRow(c.distortion());
    intri << "H_" + n << c.height();
    intri << "W_" + n << c.width();
    extri << "R_" + n << ToCv(c.RotationVector());
    extri << "Rot_" + n << ToCv(c.rotation());
    extri << "T_" + n << ToCv(c.translation() / kMetresToMm);
  }
  SaveWritten(intri_path, intri);
  SaveWritten(extri_path, extri);
}

Rig ReadPose2Sim(const fs::path& path) {
  const std::string src = path.string();
  RequireFile(path);
  const toml::table root = ParseTomlFile(src);
  // toml++ tables are sorted by key; the file's order is the rig's order.
  std::vector<std::pair<const toml::table*, std::string>> sections;
  for (auto&& [key, node] : root) {
    const std::string k(key.str());
    if (k == "metadata") continue;
    const toml::table* t = node.as_table();
    if (t == nullptr) {
      throw InputError(src, TomlWhere(k, node),
                       "expected a camera table [" + k + "], got a " + TypeName(node));
    }
    sections.emplace_back(t, k);
  }
  std::stable_sort(sections.begin(), sections.end(), [](const auto& a, const auto& b) {
    return a.first->source().begin < b.first->source().begin;
  });
  if (sections.empty()) throw InputError(src, "", "no camera tables ([cam_01] ...)");
  Rig rig;
  for (const auto& [t, key] : sections) {
    Camera c = ReadPose2SimCamera(*t, key, src);
    if (rig.IndexOf(c.name())) {
      throw InputError(src, Key(key + ".name"), "camera name " + c.name() + " used twice");
    }
    rig.Add(std::move(c));
  }
  return rig;
}

void WritePose2Sim(const fs::path& path, const Rig& rig) {
  toml::table root;
  // Zero-padded so that toml++'s sorted output keeps the rig's order.
  const int digits = std::max<int>(2, static_cast<int>(std::to_string(rig.size()).size()));
  for (size_t i = 0; i < rig.size(); ++i) {
    const Camera& c = rig[i];
    std::string index = std::to_string(i + 1);
    index.insert(0, static_cast<size_t>(digits) - index.size(), '0');
    const Distortion& d = c.distortion();
    toml::array dist{d.k1, d.k2, d.p1, d.p2};
    if (d.k3 != 0.0) dist.push_back(d.k3);
    const Eigen::Vector3d r = c.RotationVector();
    const Eigen::Vector3d t = c.translation() / kMetresToMm;
    toml::table cam{
        {"name", c.name()},
        {"size", toml::array{double(c.width()), double(c.height())}},
        {"matrix", toml::array{toml::array{c.fx(), 0.0, c.cx()}, toml::array{0.0, c.fy(), c.cy()},
                               toml::array{0.0, 0.0, 1.0}}},
        {"distortions", dist},
        {"rotation", toml::array{r[0], r[1], r[2]}},
        {"translation", toml::array{t[0], t[1], t[2]}},
        {"fisheye", false},
    };
    root.insert("cam_" + index, std::move(cam));
  }
  root.insert("metadata", toml::table{{"adjusted", false}, {"error", 0.0}});
  RequireParentDir(path);
  std::ostringstream out;
  out << root << "\n";
  WriteFileAtomically(path, out.str());
}

Rig ReadRig(const fs::path& path, std::optional<ImageSize> image_size) {
  const std::string src = path.string();
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(src, "", "file or directory not found");
  if (fs::is_directory(path, ec)) {
    if (fs::exists(path / "intri.yml") && fs::exists(path / "extri.yml")) {
      return ReadEasyMocap(path / "intri.yml", path / "extri.yml", image_size);
    }
    std::vector<std::string> folders;
    for (const fs::directory_entry& e : fs::directory_iterator(path, ec)) {
      if (e.is_directory() && fs::exists(e.path() / "config.xml")) {
        folders.push_back(e.path().filename().string());
      }
    }
    if (folders.empty()) {
      throw InputError(src, "",
                       "no calibration found: expected intri.yml + extri.yml, or camera folders "
                       "holding config.xml");
    }
    std::sort(folders.begin(), folders.end(), NaturalLess);
    Rig rig;
    for (const std::string& f : folders) {
      rig.Add(ReadOpenCvCalibration(path / f / "config.xml", image_size, f));
    }
    return rig;
  }
  const std::string ext = path.extension().string();
  const std::string file_name = path.filename().string();
  if (ext == ".toml") return ReadPose2Sim(path);
  if (ext != ".xml" && ext != ".yml" && ext != ".yaml" && ext != ".json") {
    throw InputError(src, "",
                     "unknown calibration format: expected a directory, .toml (Pose2Sim), or "
                     ".xml/.yml/.yaml/.json (OpenCV, EasyMocap)");
  }
  if (file_name.find("extri") != std::string::npos) {
    return ReadEasyMocap(SwapInFileName(path, "extri", "intri"), path, image_size);
  }
  if (file_name.find("intri") != std::string::npos || !OpenRead(path)["names"].empty()) {
    return ReadEasyMocap(path, SwapInFileName(path, "intri", "extri"), image_size);
  }
  Rig rig;
  rig.Add(ReadOpenCvCalibration(path, image_size));
  return rig;
}

}  // namespace umbra::camera
