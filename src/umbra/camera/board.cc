#include "umbra/camera/board.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "umbra/util/error.h"

namespace umbra::camera {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<Eigen::Vector2d> FromCv(const std::vector<cv::Point2f>& p) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(p.size());
  for (const auto& q : p) out.emplace_back(q.x, q.y);
  return out;
}

cv::Mat ToGray8(const cv::Mat& image) {
  cv::Mat gray;
  if (image.channels() == 3)
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  else if (image.channels() == 4)
    cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY);
  else
    gray = image;
  if (gray.depth() != CV_8U) {
    double lo = 0, hi = 0;
    cv::minMaxLoc(gray, &lo, &hi);
    cv::Mat g8;
    gray.convertTo(g8, CV_8U, hi > lo ? 255.0 / (hi - lo) : 1.0,
                   hi > lo ? -lo * 255.0 / (hi - lo) : 0);
    gray = g8;
  }
  return gray;
}

// Smallest distance between neighbouring corners of the grid (pixels).
double MinSpacing(const std::vector<cv::Point2f>& c, const BoardSpec& spec) {
  double best = std::numeric_limits<double>::infinity();
  for (int j = 0; j < spec.rows; ++j)
    for (int i = 0; i < spec.cols; ++i) {
      const cv::Point2f& p = c[j * spec.cols + i];
      if (i + 1 < spec.cols) best = std::min(best, cv::norm(p - c[j * spec.cols + i + 1]));
      if (j + 1 < spec.rows) best = std::min(best, cv::norm(p - c[(j + 1) * spec.cols + i]));
    }
  return best;
}

// Sub-pixel saddle points; a corner that moves by more than a third of the spacing (blur or a
// neighbouring edge captured it) keeps its position.
void Refine(const cv::Mat& gray, std::vector<cv::Point2f>& corners, const BoardSpec& spec) {
  const double spacing = MinSpacing(corners, spec);
  const int win = std::clamp(static_cast<int>(std::lround(spacing * 0.4)), 2, 11);
  std::vector<cv::Point2f> refined = corners;
  cv::cornerSubPix(gray, refined, cv::Size(win, win), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 0.01));
  for (std::size_t k = 0; k < corners.size(); ++k)
    if (cv::norm(refined[k] - corners[k]) < spacing / 3) corners[k] = refined[k];
}

// A detection is a grid when a homography maps the board's corner lattice onto it to within a
// quarter of the corner spacing (lens distortion bends it less than that over a board).
bool IsGrid(const std::vector<cv::Point2f>& c, const BoardSpec& spec, int width, int height) {
  if (static_cast<int>(c.size()) != spec.num_corners()) return false;
  for (const auto& p : c)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || p.x < -0.5 || p.y < -0.5 ||
        p.x > width - 0.5 || p.y > height - 0.5)
      return false;
  const double spacing = MinSpacing(c, spec);
  if (!(spacing > 1.0)) return false;
  std::vector<cv::Point2f> lattice;
  for (int j = 0; j < spec.rows; ++j)
    for (int i = 0; i < spec.cols; ++i) lattice.emplace_back(i, j);
  const cv::Mat h = cv::findHomography(lattice, c, 0);
  if (h.empty()) return false;
  std::vector<cv::Point2f> mapped;
  cv::perspectiveTransform(lattice, mapped, h);
  for (std::size_t k = 0; k < c.size(); ++k)
    if (cv::norm(mapped[k] - c[k]) > 0.25 * spacing) return false;
  return true;
}

// Mean grey level around the image point that the corner lattice's homography puts at lattice
// coordinates (x, y) (in corner units, corner (0, 0) at the origin).
double GreyAt(const cv::Mat& gray, const cv::Mat& lattice_to_image, double x, double y) {
  std::vector<cv::Point2f> in{cv::Point2f(static_cast<float>(x), static_cast<float>(y))}, out;
  cv::perspectiveTransform(in, out, lattice_to_image);
  const int u = static_cast<int>(std::lround(out[0].x));
  const int v = static_cast<int>(std::lround(out[0].y));
  double sum = 0;
  int n = 0;
  for (int dv = -1; dv <= 1; ++dv)
    for (int du = -1; du <= 1; ++du) {
      const int uu = u + du, vv = v + dv;
      if (uu < 0 || vv < 0 || uu >= gray.cols || vv >= gray.rows) continue;
      sum += gray.at<std::uint8_t>(vv, uu);
      ++n;
    }
  return n ? sum / n : kNaN;
}

// On a board that a half turn changes (cols + rows odd), the squares beyond corner 0 and beyond
// the last corner differ in colour: label so that the one beyond corner 0 is the dark one.
void NormaliseColour(const cv::Mat& gray, std::vector<cv::Point2f>& c, const BoardSpec& spec) {
  if (spec.HalfTurnSymmetric()) return;
  std::vector<cv::Point2f> lattice;
  for (int j = 0; j < spec.rows; ++j)
    for (int i = 0; i < spec.cols; ++i) lattice.emplace_back(i, j);
  const cv::Mat h = cv::findHomography(lattice, c, 0);
  if (h.empty()) return;
  const double first = GreyAt(gray, h, -0.5, -0.5);
  const double last = GreyAt(gray, h, spec.cols - 0.5, spec.rows - 0.5);
  if (std::isfinite(first) && std::isfinite(last) && first > last)
    std::reverse(c.begin(), c.end());  // the half turn
}

// `fast_check`: OpenCV's quick test for a board first. On a whole image without a findable
// board the full search can take tens of seconds (its quad grouping explodes on many small
// squares); on a rectified board view the quick test wrongly gives up, and the search is fast.
std::optional<std::vector<cv::Point2f>> OpenCvDetect(const cv::Mat& gray, const BoardSpec& spec,
                                                     bool fast_check) {
  std::vector<cv::Point2f> corners;
  int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE;
  if (fast_check) flags |= cv::CALIB_CB_FAST_CHECK;
  if (!cv::findChessboardCorners(gray, cv::Size(spec.cols, spec.rows), corners, flags))
    return std::nullopt;
  return corners;
}

// Black squares of a rectified board view fitted to the square lattice: the view's board is
// nearly fronto-parallel, so the black squares (separated by eroding them until their number is
// right) have centres on a regular lattice; a homography fitted to them gives the inner corners
// at the half-integer lattice points.
std::optional<std::vector<cv::Point2f>> LatticeDetect(const cv::Mat& rect, const BoardSpec& spec,
                                                      double square_px) {
  const int nx = spec.cols + 1, ny = spec.rows + 1;
  const int total = nx * ny;
  const std::set<int> expected{total / 2, (total + 1) / 2};
  cv::Mat dark;
  cv::threshold(rect, dark, 0, 255, cv::THRESH_BINARY_INV | cv::THRESH_OTSU);
  for (int r = 0; r <= static_cast<int>(square_px / 2); ++r) {
    cv::Mat eroded;
    if (r == 0)
      eroded = dark;
    else
      cv::erode(dark, eroded, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * r + 1, 2 * r + 1}));
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(eroded, labels, stats, centroids, 8);
    std::vector<cv::Point2d> centres;
    for (int k = 1; k < n; ++k) {
      const int x = stats.at<int>(k, cv::CC_STAT_LEFT), y = stats.at<int>(k, cv::CC_STAT_TOP);
      const int w = stats.at<int>(k, cv::CC_STAT_WIDTH), h = stats.at<int>(k, cv::CC_STAT_HEIGHT);
      if (stats.at<int>(k, cv::CC_STAT_AREA) < 3) continue;
      if (x == 0 || y == 0 || x + w == rect.cols || y + h == rect.rows) continue;  // off the board
      centres.emplace_back(centroids.at<double>(k, 0), centroids.at<double>(k, 1));
    }
    if (!expected.count(static_cast<int>(centres.size()))) continue;
    for (int transposed = 0; transposed < 2; ++transposed) {
      const int gx = transposed ? ny : nx, gy = transposed ? nx : ny;
      double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
      for (const auto& c : centres) {
        x0 = std::min(x0, c.x), x1 = std::max(x1, c.x), y0 = std::min(y0, c.y),
        y1 = std::max(y1, c.y);
      }
      if (!(x1 > x0) || !(y1 > y0)) continue;
      std::vector<cv::Point2f> lattice(centres.size());
      for (std::size_t k = 0; k < centres.size(); ++k)
        lattice[k] =
            cv::Point2f(static_cast<float>(std::round((centres[k].x - x0) / (x1 - x0) * (gx - 1))),
                        static_cast<float>(std::round((centres[k].y - y0) / (y1 - y0) * (gy - 1))));
      std::vector<cv::Point2f> image(centres.begin(), centres.end());
      cv::Mat h;
      bool ok = false;
      for (int iteration = 0; iteration < 4; ++iteration) {
        // A checkerboard's black squares: distinct lattice points of one colour parity.
        std::set<std::pair<int, int>> seen;
        int parity = -1;
        ok = true;
        for (const auto& l : lattice) {
          const int a = static_cast<int>(l.x), b = static_cast<int>(l.y);
          if (a < 0 || b < 0 || a >= gx || b >= gy || !seen.insert({a, b}).second ||
              (parity >= 0 && (a + b) % 2 != parity)) {
            ok = false;
            break;
          }
          parity = (a + b) % 2;
        }
        if (!ok) break;
        h = cv::findHomography(lattice, image, 0);
        if (h.empty()) {
          ok = false;
          break;
        }
        std::vector<cv::Point2f> back;
        cv::perspectiveTransform(image, back, h.inv());
        bool changed = false;
        for (std::size_t k = 0; k < back.size(); ++k) {
          const cv::Point2f l(std::round(back[k].x), std::round(back[k].y));
          if (l != lattice[k]) changed = true;
          lattice[k] = l;
        }
        if (!changed) break;
      }
      if (!ok || h.empty()) continue;
      std::vector<cv::Point2f> mapped;
      cv::perspectiveTransform(lattice, mapped, h);
      const double spacing = std::min((x1 - x0) / (gx - 1), (y1 - y0) / (gy - 1));
      bool fits = true;
      for (std::size_t k = 0; k < mapped.size(); ++k)
        if (cv::norm(mapped[k] - image[k]) > 0.25 * spacing) fits = false;
      if (!fits) continue;
      std::vector<cv::Point2f> inner, corners;
      for (int j = 0; j < spec.rows; ++j)
        for (int i = 0; i < spec.cols; ++i)
          inner.emplace_back(transposed ? j + 0.5f : i + 0.5f, transposed ? i + 0.5f : j + 0.5f);
      cv::perspectiveTransform(inner, corners, h);
      return corners;
    }
  }
  return std::nullopt;
}

// Bright regions shaped like a quadrilateral with dark holes: where a board on a darker floor
// can be. Largest number of holes first.
std::vector<std::vector<cv::Point2f>> BoardCandidates(const cv::Mat& gray, const BoardSpec& spec) {
  cv::Mat bright;
  cv::threshold(gray, bright, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Vec4i> hierarchy;
  cv::findContours(bright, contours, hierarchy, cv::RETR_CCOMP, cv::CHAIN_APPROX_SIMPLE);
  const double min_area = 3.0 * (spec.cols + 1) * (spec.rows + 1);
  std::vector<std::pair<int, std::vector<cv::Point2f>>> found;
  for (std::size_t i = 0; i < contours.size(); ++i) {
    if (hierarchy[i][3] >= 0) continue;  // a hole
    if (cv::contourArea(contours[i]) < min_area) continue;
    int holes = 0;
    for (int h = hierarchy[i][2]; h >= 0; h = hierarchy[h][0])
      if (cv::contourArea(contours[h]) >= 2.0) ++holes;
    if (holes < 3) continue;
    std::vector<cv::Point> hull, quad;
    cv::convexHull(contours[i], hull);
    const double perimeter = cv::arcLength(hull, true);
    for (double eps = 0.01; eps <= 0.1; eps += 0.005) {
      cv::approxPolyDP(hull, quad, eps * perimeter, true);
      if (quad.size() <= 4) break;
    }
    if (quad.size() != 4 || !cv::isContourConvex(quad)) continue;
    found.emplace_back(holes, std::vector<cv::Point2f>(quad.begin(), quad.end()));
  }
  std::stable_sort(found.begin(), found.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<std::vector<cv::Point2f>> out;
  for (auto& f : found)
    if (out.size() < 6) out.push_back(std::move(f.second));
  return out;
}

}  // namespace

BoardSpec ParseBoardSpec(const std::string& text, const std::string& source) {
  const std::string expected =
      "expected COLSxROWS:SQUARE, the inner corners per row and column (each >= 2) and the "
      "square size in mm, e.g. 8x6:115; got '" +
      text + "'";
  const auto x = text.find('x');
  const auto colon = text.find(':');
  if (x == std::string::npos || colon == std::string::npos || colon < x)
    throw InputError(source, "", expected);
  auto integer = [&](const std::string& s) {
    int v = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size())
      throw InputError(source, "", expected);
    return v;
  };
  BoardSpec spec;
  spec.cols = integer(text.substr(0, x));
  spec.rows = integer(text.substr(x + 1, colon - x - 1));
  const std::string size = text.substr(colon + 1);
  double square = 0;
  const auto r = std::from_chars(size.data(), size.data() + size.size(), square);
  if (size.empty() || r.ec != std::errc() || r.ptr != size.data() + size.size())
    throw InputError(source, "", expected);
  spec.square_mm = square;
  if (spec.cols < 2 || spec.rows < 2)
    throw InputError(source, "",
                     "a board needs at least 2x2 inner corners, got " + std::to_string(spec.cols) +
                         "x" + std::to_string(spec.rows) + " ('" + text + "')");
  if (spec.cols > 100 || spec.rows > 100)
    throw InputError(source, "", "at most 100 inner corners per side, got '" + text + "'");
  if (!(spec.square_mm > 0) || !std::isfinite(spec.square_mm))
    throw InputError(source, "",
                     "the square size must be a positive length in mm, got '" + text + "'");
  return spec;
}

std::string ToString(const BoardSpec& spec) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%dx%d:%g", spec.cols, spec.rows, spec.square_mm);
  return buf;
}

std::vector<Eigen::Vector3d> BoardObjectPoints(const BoardSpec& spec) {
  std::vector<Eigen::Vector3d> out;
  for (int j = 0; j < spec.rows; ++j)
    for (int i = 0; i < spec.cols; ++i) out.emplace_back(i * spec.square_mm, j * spec.square_mm, 0);
  return out;
}

std::vector<Eigen::Vector2d> Relabel(const std::vector<Eigen::Vector2d>& corners,
                                     const BoardSpec& spec, BoardRelabel how) {
  UMBRA_CHECK(static_cast<int>(corners.size()) == spec.num_corners(), "corner count");
  std::vector<Eigen::Vector2d> out(corners.size());
  for (int j = 0; j < spec.rows; ++j)
    for (int i = 0; i < spec.cols; ++i) {
      int si = i, sj = j;
      if (how == BoardRelabel::kHalfTurn || how == BoardRelabel::kMirrorI) si = spec.cols - 1 - i;
      if (how == BoardRelabel::kHalfTurn || how == BoardRelabel::kMirrorJ) sj = spec.rows - 1 - j;
      out[j * spec.cols + i] = corners[sj * spec.cols + si];
    }
  return out;
}

std::optional<BoardDetection> DetectBoard(const cv::Mat& image, const BoardSpec& spec) {
  if (image.empty() || spec.num_corners() < 4) return std::nullopt;
  const cv::Mat gray = ToGray8(image);
  auto finish = [&](std::vector<cv::Point2f> c,
                    const char* method) -> std::optional<BoardDetection> {
    if (!IsGrid(c, spec, gray.cols, gray.rows)) return std::nullopt;
    NormaliseColour(gray, c, spec);
    return BoardDetection{FromCv(c), method};
  };
  if (auto c = OpenCvDetect(gray, spec, true)) {
    Refine(gray, *c, spec);
    if (auto d = finish(*c, "opencv")) return d;
  }
  // The rectified view: the candidate quadrilateral mapped onto a rectangle of `square_px`
  // pixels per square (the paper's margin counted as one square), in both orientations since
  // which side of the quadrilateral is the board's long side is not known.
  constexpr double square_px = 28.0;
  for (const auto& quad : BoardCandidates(gray, spec)) {
    for (int transposed = 0; transposed < 2; ++transposed) {
      const int w = static_cast<int>(square_px * ((transposed ? spec.rows : spec.cols) + 3));
      const int h = static_cast<int>(square_px * ((transposed ? spec.cols : spec.rows) + 3));
      const std::vector<cv::Point2f> target{{0, 0},
                                            {static_cast<float>(w), 0},
                                            {static_cast<float>(w), static_cast<float>(h)},
                                            {0, static_cast<float>(h)}};
      const cv::Mat to_rect = cv::getPerspectiveTransform(quad, target);
      cv::Mat rect;
      cv::warpPerspective(gray, rect, to_rect, cv::Size(w, h), cv::INTER_CUBIC,
                          cv::BORDER_REPLICATE);
      const char* method = "rectified";
      auto found = OpenCvDetect(rect, spec, false);
      if (found) {
        Refine(rect, *found, spec);
      } else {
        // Not refined: the lattice homography is fitted to all black squares at once, while
        // the saddle points of squares a few pixels tall, blurred and blooming, are biased.
        found = LatticeDetect(rect, spec, square_px);
        method = "lattice";
      }
      if (!found) continue;
      std::vector<cv::Point2f> back;
      cv::perspectiveTransform(*found, back, to_rect.inv());
      if (auto d = finish(back, method)) return d;
    }
  }
  return std::nullopt;
}

BoardPose EstimateBoardPose(const Camera& camera, const std::vector<Eigen::Vector2d>& corners,
                            const BoardSpec& spec) {
  if (static_cast<int>(corners.size()) != spec.num_corners())
    throw InputError("board", "", "expected " + std::to_string(spec.num_corners()) + " corners");
  std::vector<cv::Point3d> object;
  for (const auto& p : BoardObjectPoints(spec)) object.emplace_back(p.x(), p.y(), p.z());
  std::vector<cv::Point2d> image;
  for (const auto& p : corners) image.emplace_back(p.x(), p.y());
  cv::Mat k(3, 3, CV_64F), dist(1, 5, CV_64F);
  const Eigen::Matrix3d km = camera.CameraMatrix();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) k.at<double>(r, c) = km(r, c);
  const Distortion& d = camera.distortion();
  dist.at<double>(0) = d.k1, dist.at<double>(1) = d.k2, dist.at<double>(2) = d.p1,
  dist.at<double>(3) = d.p2, dist.at<double>(4) = d.k3;
  cv::Mat rvec, tvec;
  cv::solvePnP(object, image, k, dist, rvec, tvec, false, cv::SOLVEPNP_IPPE);
  cv::solvePnPRefineLM(object, image, k, dist, rvec, tvec);
  std::vector<cv::Point2d> projected;
  cv::projectPoints(object, rvec, tvec, k, dist, projected);
  double sum = 0;
  for (std::size_t i = 0; i < image.size(); ++i) {
    const cv::Point2d e = projected[i] - image[i];
    sum += e.dot(e);
  }
  cv::Mat rm;
  cv::Rodrigues(rvec, rm);
  BoardPose pose;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) pose.rotation(r, c) = rm.at<double>(r, c);
    pose.translation[r] = tvec.at<double>(r);
  }
  pose.rms_px = std::sqrt(sum / image.size());
  pose.corners = corners;
  // Seen from the board's -z side: relabel by a mirror, which is a half turn of the board frame
  // about a board axis (x' = (cols - 1) s - x, z' = -z, or the same for y), so the pose follows
  // without solving again. Of the two mirrors, the one that keeps the colour convention of
  // NormaliseColour (it changes a square's parity by cols resp. rows).
  const Eigen::Vector3d centre = -pose.rotation.transpose() * pose.translation;
  if (centre.z() < 0) {
    const bool mirror_i = spec.HalfTurnSymmetric() || spec.cols % 2 == 0;
    pose.relabel = mirror_i ? BoardRelabel::kMirrorI : BoardRelabel::kMirrorJ;
    const Eigen::Matrix3d flip = mirror_i ? Eigen::Vector3d(-1, 1, -1).asDiagonal()
                                          : Eigen::Vector3d(1, -1, -1).asDiagonal();
    const Eigen::Vector3d shift = mirror_i
                                      ? Eigen::Vector3d((spec.cols - 1) * spec.square_mm, 0, 0)
                                      : Eigen::Vector3d(0, (spec.rows - 1) * spec.square_mm, 0);
    pose.translation += pose.rotation * shift;
    pose.rotation = pose.rotation * flip;
    pose.corners = Relabel(corners, spec, pose.relabel);
  }
  return pose;
}

}  // namespace umbra::camera
