#include "umbra/io/capture_builder.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <regex>
#include <set>

#include "umbra/camera/calibration_io.h"
#include "umbra/util/error.h"

namespace umbra::io {
namespace fs = std::filesystem;
namespace {

std::string Fmt(const char* format, double a) {
  char buf[96];
  std::snprintf(buf, sizeof buf, format, a);
  return buf;
}

std::string Join(const std::vector<std::string>& items, const std::string& sep = ", ") {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : sep) + s;
  return out;
}

std::string Absolute(const std::string& path) {
  std::error_code ec;
  const fs::path p = fs::absolute(fs::path(path), ec);
  return (ec ? fs::path(path) : p).lexically_normal().string();
}

// A regular expression matching one path component written with "{cam}" (the first one
// captured, later ones must be equal) and printf frame conversions (any digits).
std::string ComponentRegex(const std::string& component) {
  std::string re;
  bool captured = false;
  for (std::size_t i = 0; i < component.size(); ++i) {
    if (component.compare(i, 5, kCamPlaceholder) == 0) {
      re += captured ? "\\1" : "(.+?)";
      captured = true;
      i += 4;
      continue;
    }
    const char ch = component[i];
    if (ch == '%') {
      if (i + 1 < component.size() && component[i + 1] == '%') {
        re += "%";
        ++i;
        continue;
      }
      std::size_t j = i + 1;
      while (j < component.size() && (component[j] == '0' || component[j] == '-' ||
                                      std::isdigit(static_cast<unsigned char>(component[j]))))
        ++j;
      if (j < component.size() &&
          (component[j] == 'd' || component[j] == 'i' || component[j] == 'u')) {
        re += "[0-9]+";
        i = j;
        continue;
      }
    }
    if (std::string("\\^$.|?*+()[]{}").find(ch) != std::string::npos) re += '\\';
    re += ch;
  }
  return re;
}

// The numbers n for which FormatFramePath(pattern, n) is an existing file, ascending.
std::vector<int> SequenceNumbers(const std::string& pattern) {
  const fs::path p(pattern);
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  const std::string name = p.filename().string();
  std::vector<int> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  const std::regex re(ComponentRegex(name));
  const std::regex digits("[0-9]+");
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string file = entry.path().filename().string();
    if (!std::regex_match(file, re)) continue;
    // The number is the digit run that formats back to this exact file name.
    for (auto it = std::sregex_iterator(file.begin(), file.end(), digits);
         it != std::sregex_iterator(); ++it) {
      const std::string run = it->str();
      if (run.size() > 9) continue;
      const int n = std::stoi(run);
      if (fs::path(FormatFramePath(pattern, n)).filename().string() == file) {
        out.push_back(n);
        break;
      }
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

bool SourceExists(const std::string& path) {
  std::error_code ec;
  if (IsFramePattern(path)) return !SequenceNumbers(path).empty();
  return fs::exists(path, ec);
}

// Calls `use(index, image)` for frames `indices` (ascending) of a video or image sequence,
// reading the video once from its start.
void ForFrames(const SourceInfo& s, const std::vector<int>& indices, const std::string& option,
               const std::function<void(int, const cv::Mat&)>& use) {
  if (!s.video) {
    for (int i : indices) {
      const std::string file = FormatFramePath(s.path, s.first + i);
      const cv::Mat img = ReadImageFile(file, option, cv::IMREAD_COLOR);
      if (img.empty()) throw InputError(option, file, "cannot decode the image");
      use(i, img);
    }
    return;
  }
  cv::VideoCapture v(s.path, cv::CAP_FFMPEG);
  if (!v.isOpened()) throw InputError(option, s.path, "cannot open the video");
  int at = 0;
  cv::Mat img;
  for (int i : indices) {
    while (at < i && v.grab()) ++at;
    if (at != i || !v.read(img) || img.empty())
      throw InputError(option, s.path, "cannot decode frame " + std::to_string(i));
    ++at;
    use(i, img);
  }
}

std::string Quoted(const std::string& s) { return "'" + s + "'"; }

}  // namespace

bool HasCamPlaceholder(const std::string& pattern) {
  return pattern.find(kCamPlaceholder) != std::string::npos;
}

std::string SubstituteCam(const std::string& pattern, const std::string& camera) {
  std::string out = pattern;
  for (std::size_t at = out.find(kCamPlaceholder); at != std::string::npos;
       at = out.find(kCamPlaceholder, at + camera.size()))
    out.replace(at, 5, camera);
  return out;
}

std::vector<std::string> DiscoverCameras(const std::string& pattern, const std::string& source) {
  if (!HasCamPlaceholder(pattern))
    throw InputError(source, "",
                     Quoted(pattern) +
                         " has no {cam} to find the cameras by: write where the "
                         "camera name goes (e.g. rec/{cam}/video.avi) or give "
                         "--cameras");
  // The fixed folder before the first component holding {cam}, and that component.
  const fs::path p(pattern);
  fs::path dir;
  std::string component;
  for (const auto& part : p) {
    if (part.string().find(kCamPlaceholder) != std::string::npos) {
      component = part.string();
      break;
    }
    dir /= part;
  }
  if (dir.empty()) dir = ".";
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InputError(source, "",
                     "folder not found: " + dir.string() + " (from " + Quoted(pattern) + ")");
  const std::regex re(ComponentRegex(component));
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    std::smatch m;
    const std::string name = entry.path().filename().string();
    if (!std::regex_match(name, m, re)) continue;
    const std::string cam = m[1].str();
    if (cam.empty() || cam.find('/') != std::string::npos) continue;
    if (SourceExists(SubstituteCam(pattern, cam))) names.insert(cam);
  }
  if (names.empty())
    throw InputError(source, "",
                     "no camera found: nothing in " + dir.string() + " matches " +
                         Quoted(component) + " such that " + Quoted(pattern) + " exists");
  std::vector<std::string> out(names.begin(), names.end());
  std::sort(out.begin(), out.end(), camera::NaturalLess);
  return out;
}

std::map<std::string, int> ParseFrameOffsets(const std::vector<std::string>& items,
                                             const std::string& source) {
  std::map<std::string, int> out;
  for (const std::string& item : items) {
    const auto eq = item.find('=');
    const std::string name = eq == std::string::npos ? "" : item.substr(0, eq);
    const std::string value = eq == std::string::npos ? "" : item.substr(eq + 1);
    int v = 0;
    const auto r = std::from_chars(value.data(), value.data() + value.size(), v);
    if (name.empty() || value.empty() || r.ec != std::errc() ||
        r.ptr != value.data() + value.size())
      throw InputError(source, "",
                       "expected CAMERA=FRAMES (e.g. cam2=3: cam2's frame 3 is the others' frame "
                       "0), got " +
                           Quoted(item));
    if (!out.emplace(name, v).second) throw InputError(source, "camera " + name, "given twice");
  }
  return out;
}

SourceInfo ProbeSource(const std::string& path, const std::string& option) {
  SourceInfo s;
  s.path = Absolute(path);
  if (IsFramePattern(path)) {
    if (fs::path(path).parent_path().string().find('%') != std::string::npos)
      throw InputError(option, "", Quoted(path) + ": only the file name may hold the frame number");
    const std::vector<int> numbers = SequenceNumbers(s.path);
    if (numbers.empty()) throw InputError(option, "", "no image matches the pattern " + s.path);
    s.first = numbers[0];
    s.frames = 1;
    while (s.frames < static_cast<int>(numbers.size()) && numbers[s.frames] == s.first + s.frames)
      ++s.frames;
    std::string first_file;
    for (int n : {s.first, s.first + s.frames - 1}) {
      const std::string file = FormatFramePath(s.path, n);
      const cv::Mat img = ReadImageFile(file, option);
      if (img.empty()) throw InputError(option, file, "cannot decode the image");
      if (!first_file.empty() && (img.cols != s.width || img.rows != s.height))
        throw InputError(option, file,
                         "is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
                             " but " + first_file + " is " + std::to_string(s.width) + "x" +
                             std::to_string(s.height) + ": a camera's images share one size");
      first_file = file;
      s.width = img.cols;
      s.height = img.rows;
    }
    return s;
  }
  std::error_code ec;
  if (!fs::is_regular_file(s.path, ec)) throw InputError(option, "", "file not found: " + s.path);
  s.video = true;
  {
    cv::VideoCapture v(s.path, cv::CAP_FFMPEG);
    if (!v.isOpened())
      throw InputError(option, s.path,
                       "cannot open as a video (not a video file, or a codec OpenCV cannot "
                       "decode)");
    s.header_frames = static_cast<int>(v.get(cv::CAP_PROP_FRAME_COUNT));
    s.fps = v.get(cv::CAP_PROP_FPS);
    if (!std::isfinite(s.fps) || s.fps <= 0 || s.fps > 1000) s.fps = 0;
    cv::Mat first;
    if (!v.read(first) || first.empty())
      throw InputError(option, s.path, "not a single frame decodes");
    s.width = first.cols;
    s.height = first.rows;
  }
  s.frames = CountVideoFrames(s.path);
  return s;
}

ClipBoard FindStillBoard(const std::string& clip, const camera::BoardSpec& board,
                         const std::string& option, int frames) {
  const SourceInfo info = ProbeSource(clip, option);
  ClipBoard out;
  out.clip = info.path;
  out.width = info.width;
  out.height = info.height;
  // A few frames spread over the clip: the board lies still, more frames only average noise.
  std::vector<int> indices;
  const int want = std::clamp(frames, 1, info.frames);
  for (int k = 0; k < want; ++k)
    indices.push_back(static_cast<int>((info.frames - 1) * (k + 0.5) / want));
  indices.erase(std::unique(indices.begin(), indices.end()), indices.end());
  std::vector<std::vector<Eigen::Vector2d>> found;
  ForFrames(info, indices, option, [&](int, const cv::Mat& image) {
    ++out.searched;
    if (auto d = camera::DetectBoard(image, board)) {
      if (out.method.empty()) out.method = d->method;
      found.push_back(std::move(d->corners));
    }
  });
  out.detections = static_cast<int>(found.size());
  if (!found.empty()) out.corners = camera::MergeStillBoard(found, board, out.clip).corners;
  return out;
}

ClipViews FindBoardViews(const std::string& clip, const camera::BoardSpec& board,
                         const std::string& option, int step,
                         const std::function<void(int, int)>& progress) {
  const SourceInfo info = ProbeSource(clip, option);
  ClipViews out;
  out.clip = info.path;
  out.width = info.width;
  out.height = info.height;
  std::vector<int> indices;
  for (int i = 0; i < info.frames; i += std::max(1, step)) indices.push_back(i);
  const int total = static_cast<int>(indices.size());
  ForFrames(info, indices, option, [&](int index, const cv::Mat& image) {
    ++out.searched;
    if (auto d = camera::DetectBoard(image, board)) {
      out.frames.push_back(index);
      out.views.push_back(std::move(d->corners));
    }
    if (progress) progress(out.searched, total);
  });
  return out;
}

CaptureNewReport BuildCapture(const CaptureNewOptions& o) {
  auto say = [&](const std::string& m) {
    if (o.progress) o.progress(m);
  };
  if (o.video.empty()) throw InputError("--video", "", "missing: the recording's videos");
  if (o.calibration.empty())
    throw InputError("--calibration", "", "missing: the cameras' calibration files");
  if (!o.board_video.empty() && !o.board)
    throw InputError("--board", "", "missing: --board-video needs the board, e.g. --board 8x6:115");
  if (o.board && o.board_video.empty())
    throw InputError("--board-video", "",
                     "missing: --board needs a clip of the board on the floor");

  CaptureNewReport report;
  // Cameras.
  std::vector<std::string> names = o.cameras;
  if (names.empty()) {
    names = DiscoverCameras(o.video, "--video");
  } else {
    std::set<std::string> seen;
    for (const auto& n : names) {
      if (n.empty()) throw InputError("--cameras", "", "a camera name is empty");
      if (!seen.insert(n).second) throw InputError("--cameras", "camera " + n, "named twice");
    }
  }
  auto per_camera = [&](const std::string& pattern, const std::string& option, bool required) {
    if (names.size() > 1 && !HasCamPlaceholder(pattern) && required)
      throw InputError(option, "",
                       Quoted(pattern) + " has no {cam}, but there are " +
                           std::to_string(names.size()) + " cameras (" + Join(names) +
                           "): write where the camera name goes, e.g. rec/{cam}/video.avi");
  };
  per_camera(o.video, "--video", true);
  if (!o.background.empty()) per_camera(o.background, "--background", true);
  if (!o.board_video.empty()) per_camera(o.board_video, "--board-video", true);
  for (const auto& [cam, offset] : o.offsets)
    if (std::find(names.begin(), names.end(), cam) == names.end())
      throw InputError("--offset", "camera " + cam,
                       "not a camera of this capture (cameras: " + Join(names) + ")");

  // Image sources: size, decodable frames, rate.
  for (const auto& name : names) {
    const std::string path = SubstituteCam(o.video, name);
    say(name + ": counting the frames of " + Absolute(path));
    SourceInfo s = ProbeSource(path, "--video");
    if (!report.sources.empty() &&
        (s.width != report.sources[0].width || s.height != report.sources[0].height))
      throw InputError("--video", s.path,
                       "is " + std::to_string(s.width) + "x" + std::to_string(s.height) + ", but " +
                           names[0] + "'s images are " + std::to_string(report.sources[0].width) +
                           "x" + std::to_string(report.sources[0].height) +
                           ": the cameras of a capture share one image size");
    report.sources.push_back(std::move(s));
  }
  const int width = report.sources[0].width, height = report.sources[0].height;
  double fps = 0;
  if (o.fps) {
    if (!(*o.fps > 0) || !std::isfinite(*o.fps))
      throw InputError("--fps", "", "expected a positive frame rate");
    fps = *o.fps;
    for (std::size_t i = 0; i < names.size(); ++i)
      if (report.sources[i].fps > 0 && std::abs(report.sources[i].fps / fps - 1) > 0.01)
        report.warnings.push_back("--fps " + Fmt("%g", fps) + " differs from " + names[i] +
                                  "'s video header (" + Fmt("%g", report.sources[i].fps) + " fps)");
  } else {
    std::vector<std::string> unknown, rates;
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (report.sources[i].fps <= 0)
        unknown.push_back(names[i]);
      else
        rates.push_back(names[i] + " " + Fmt("%g", report.sources[i].fps));
    }
    if (!unknown.empty())
      throw InputError("--fps", "",
                       "missing: the frame rate of " + Join(unknown) +
                           " is not known (an image sequence, or a video header without it); "
                           "give --fps");
    fps = report.sources[0].fps;
    for (std::size_t i = 1; i < names.size(); ++i)
      if (std::abs(report.sources[i].fps / fps - 1) > 1e-3)
        throw InputError("--fps", "",
                         "the videos disagree on the frame rate (" + Join(rates) +
                             " fps) but the cameras of a capture share one: give --fps if a "
                             "header is wrong, or convert the videos");
  }

  // Common frame range. Camera c's own frame number g + offset_c is shown at the moment g; the
  // capture's frame 0 is the first moment every camera has a frame.
  int g0 = std::numeric_limits<int>::min(), g1 = std::numeric_limits<int>::max();
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto it = o.offsets.find(names[i]);
    const int off = it == o.offsets.end() ? 0 : it->second;
    g0 = std::max(g0, report.sources[i].first - off);
    g1 = std::min(g1, report.sources[i].first + report.sources[i].frames - off);
  }
  if (g1 <= g0) {
    std::string ranges;
    for (std::size_t i = 0; i < names.size(); ++i) {
      const auto it = o.offsets.find(names[i]);
      const int off = it == o.offsets.end() ? 0 : it->second;
      ranges += (ranges.empty() ? "" : ", ") + names[i] + " " +
                std::to_string(report.sources[i].first - off) + ".." +
                std::to_string(report.sources[i].first + report.sources[i].frames - off - 1);
    }
    throw InputError("--offset", "",
                     "after the offsets the cameras share no frame (each camera's frames on the "
                     "common clock: " +
                         ranges + ")");
  }

  // Calibrations, in the calibration's own world.
  std::vector<camera::Camera> originals;
  std::vector<std::string> original_files;
  std::map<std::string, camera::Rig> loaded;
  for (const auto& name : names) {
    const std::string file = Absolute(SubstituteCam(o.calibration, name));
    std::error_code ec;
    if (!fs::exists(file, ec))
      throw InputError("--calibration", "camera " + name, "file not found: " + file);
    auto it = loaded.find(file);
    if (it == loaded.end()) {
      // Without the video's size first, so that a file for other images is reported below
      // with both sizes; a file without a size (some OpenCV XML) takes the video's.
      camera::Rig rig;
      try {
        rig = camera::ReadRig(file);
      } catch (const InputError&) {
        rig = camera::ReadRig(file, camera::ImageSize{width, height});
      }
      it = loaded.emplace(file, std::move(rig)).first;
    }
    const camera::Rig& rig = it->second;
    const camera::Camera* found =
        rig.size() == 1 && HasCamPlaceholder(o.calibration) ? &rig[0] : rig.Find(name);
    if (!found)
      throw InputError(
          "--calibration", "camera " + name,
          file + " holds no camera named " + Quoted(name) + " (it has: " + Join(rig.Names()) + ")");
    if (found->width() != width || found->height() != height)
      throw InputError("--calibration", "camera " + name,
                       "the calibration " + file + " is for " + std::to_string(found->width()) +
                           "x" + std::to_string(found->height()) + " images, but the video is " +
                           std::to_string(width) + "x" + std::to_string(height));
    originals.emplace_back(name, width, height, found->CameraMatrix(), found->distortion(),
                           found->rotation(), found->translation());
    original_files.push_back(file);
  }
  const camera::Rig original_rig(originals);

  // Background clips.
  if (!o.background.empty()) {
    for (const auto& name : names) {
      const std::string path = SubstituteCam(o.background, name);
      say(name + ": counting the frames of " + Absolute(path));
      SourceInfo s = ProbeSource(path, "--background");
      if (s.width != width || s.height != height)
        throw InputError("--background", s.path,
                         "is " + std::to_string(s.width) + "x" + std::to_string(s.height) +
                             ", the recording " + std::to_string(width) + "x" +
                             std::to_string(height));
      if (!s.video && s.first != 0)
        throw InputError("--background", s.path,
                         "background images must be numbered from 0 (capture.toml reads frames "
                         "0..N-1); the first here is " +
                             std::to_string(s.first));
      report.backgrounds.push_back(std::move(s));
    }
  }

  // The floor and the metric scale from a board on the floor.
  camera::AlignOptions align;
  double unit = camera::GuessUnitScale(original_rig);
  std::string board_note;
  if (o.board) {
    std::vector<std::vector<Eigen::Vector2d>> corners(names.size());
    for (std::size_t i = 0; i < names.size(); ++i) {
      const std::string path = SubstituteCam(o.board_video, names[i]);
      say(names[i] + ": looking for the board in " + Absolute(path));
      ClipBoard b = FindStillBoard(path, *o.board, "--board-video");
      if (b.width != width || b.height != height)
        throw InputError("--board-video", b.clip,
                         "is " + std::to_string(b.width) + "x" + std::to_string(b.height) +
                             ", the recording " + std::to_string(width) + "x" +
                             std::to_string(height));
      if (b.corners.empty())
        report.warnings.push_back("the board was not found in " + names[i] + "'s clip " + b.clip);
      corners[i] = b.corners;
      report.board_camera_names.push_back(names[i]);
      report.board_cameras.push_back(std::move(b));
    }
    const camera::TriangulatedBoard t =
        camera::TriangulateBoard(original_rig, corners, *o.board, "--board-video");
    const double measured = t.square_mean * unit;
    report.board_scale_error = measured / o.board->square_mm - 1.0;
    report.scale_verified = true;
    double worst_rms = 0;
    for (double r : t.camera_rms_px) worst_rms = std::max(worst_rms, r);
    if (worst_rms > 5.0)
      report.warnings.push_back("the board's corners triangulated by the calibration reproject " +
                                Fmt("%.1f", worst_rms) +
                                " px off in some camera: the cameras' calibrations do not agree "
                                "well with each other");
    board_note = "board " + camera::ToString(*o.board) + " seen by " +
                 std::to_string(t.cameras.size()) + " cameras: squares measure " +
                 Fmt("%.1f", measured) + " mm (" + Fmt("%+.1f", 100 * report.board_scale_error) +
                 " %), corners reproject within " + Fmt("%.2f", worst_rms) + " px";
    if (std::abs(report.board_scale_error) > o.scale_tolerance) {
      if (!o.fix_scale)
        throw InputError(
            "--calibration", "",
            "its metric scale is wrong: through it the board's squares measure " +
                Fmt("%.1f", measured) + " mm, not " + Fmt("%g", o.board->square_mm) + " mm (" +
                Fmt("%+.1f", 100 * report.board_scale_error) + " %, more than the " +
                Fmt("%g", 100 * o.scale_tolerance) +
                " % allowed). Recalibrate (umbra calibrate extrinsics, docs/calibration.md), or "
                "give --fix-scale to scale the calibration's world by " +
                Fmt("%.4f", o.board->square_mm / measured) +
                " if its cameras are otherwise right (corners reproject within " +
                Fmt("%.2f", worst_rms) + " px)");
      unit *= o.board->square_mm / measured;
      const std::string fixed = "--fix-scale: scaled the calibration's world by " +
                                Fmt("%.4f", o.board->square_mm / measured) +
                                " so that the board's squares measure " +
                                Fmt("%g", o.board->square_mm) + " mm";
      report.warnings.push_back(fixed);
      board_note += "; " + fixed;
    }
    align.floor = camera::Plane{t.normal, t.offset};
    report.board = t;
  } else {
    report.warnings.push_back(
        "the metric scale is not verified (no board clip: --board-video, --board); "
        "umbra calibrate check measures a board through the calibration");
  }
  // Left to AlignRig (which notes a change to metres) unless the board rescaled it.
  if (unit != camera::GuessUnitScale(original_rig)) align.scale = unit;
  report.alignment = camera::AlignRig(original_rig, align, "--calibration");
  for (const auto& w : report.alignment.warnings) report.warnings.push_back(w);

  // The capture.
  Capture& c = report.capture;
  c.fps = fps;
  c.first_frame = 0;
  c.frame_count = g1 - g0;
  c.width = width;
  c.height = height;
  c.realism = "real";
  std::string generator =
      "umbra capture new --video " + Quoted(o.video) + " --calibration " + Quoted(o.calibration);
  if (!o.background.empty()) generator += " --background " + Quoted(o.background);
  if (!o.cameras.empty()) generator += " --cameras " + Join(o.cameras, ",");
  if (o.fps) generator += " --fps " + Fmt("%g", *o.fps);
  for (const auto& [cam, off] : o.offsets)
    generator += " --offset " + cam + "=" + std::to_string(off);
  if (o.board)
    generator +=
        " --board-video " + Quoted(o.board_video) + " --board " + camera::ToString(*o.board);
  if (o.fix_scale) generator += " --fix-scale";
  c.generator = generator;
  for (std::size_t i = 0; i < names.size(); ++i) {
    CaptureCamera cam;
    cam.name = names[i];
    cam.calibration = "calibration/" + names[i] + ".xml";
    cam.original_calibration = original_files[i];
    const SourceInfo& s = report.sources[i];
    cam.images = s.path;
    const auto it = o.offsets.find(names[i]);
    cam.frame_offset = g0 + (it == o.offsets.end() ? 0 : it->second);
    if (s.video) cam.images_decoded_frames = s.frames;
    if (!report.backgrounds.empty()) {
      const SourceInfo& b = report.backgrounds[i];
      cam.background = b.path;
      cam.background_frames = b.frames;
      if (b.video) cam.background_decoded_frames = b.frames;
    }
    c.cameras.push_back(std::move(cam));
  }
  c.rig = report.alignment.rig;
  CaptureCalibrationNote& note = c.calibration_note;
  note.present = true;
  note.rotation = report.alignment.transform.rotation;
  note.translation = report.alignment.transform.translation;
  note.scale = report.alignment.transform.scale;
  note.floor = report.alignment.floor_source;
  std::vector<std::string> notes = report.alignment.notes;
  if (!board_note.empty()) notes.push_back(board_note);
  if (!report.scale_verified) notes.push_back("metric scale not verified (no board)");
  note.notes = Join(notes, "; ");
  return report;
}

Capture WriteNewCapture(const CaptureNewReport& report, const fs::path& dir) {
  WriteCapture(report.capture, dir);
  Capture back = ReadCapture(dir);
  ValidateOptions v;
  v.require_initial_pose = false;  // umbra init adds it
  ValidateCapture(back, v);
  return back;
}

}  // namespace umbra::io
