#include "umbra/camera/board_calibration.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/calib3d.hpp>

#include "umbra/util/error.h"

namespace umbra::camera {
namespace {

constexpr BoardRelabel kAllRelabels[] = {BoardRelabel::kIdentity, BoardRelabel::kHalfTurn,
                                         BoardRelabel::kMirrorI, BoardRelabel::kMirrorJ};

double MeanDistance(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b) {
  double sum = 0;
  for (std::size_t i = 0; i < a.size(); ++i) sum += (a[i] - b[i]).norm();
  return a.empty() ? 0.0 : sum / a.size();
}

// Distances between neighbouring corners (along rows and along columns).
std::vector<double> SquareSizes(const std::vector<Eigen::Vector3d>& p, const BoardSpec& spec) {
  std::vector<double> out;
  for (int j = 0; j < spec.rows; ++j)
    for (int i = 0; i < spec.cols; ++i) {
      const Eigen::Vector3d& a = p[j * spec.cols + i];
      if (i + 1 < spec.cols) out.push_back((p[j * spec.cols + i + 1] - a).norm());
      if (j + 1 < spec.rows) out.push_back((p[(j + 1) * spec.cols + i] - a).norm());
    }
  return out;
}

// The world point on the line of sight of every normalised ray: linear triangulation (the
// homogeneous least-squares solution of u P3 - P1 = 0, v P3 - P2 = 0 over the cameras).
Eigen::Vector3d Triangulate(const std::vector<const Camera*>& cams,
                            const std::vector<Eigen::Vector2d>& normalised) {
  Eigen::MatrixXd a(2 * cams.size(), 4);
  for (std::size_t k = 0; k < cams.size(); ++k) {
    Eigen::Matrix<double, 3, 4> p;
    p.leftCols<3>() = cams[k]->rotation();
    p.col(3) = cams[k]->translation();
    // Rows scaled to unit norm so that no camera dominates by its distance.
    Eigen::RowVector4d r1 = normalised[k].x() * p.row(2) - p.row(0);
    Eigen::RowVector4d r2 = normalised[k].y() * p.row(2) - p.row(1);
    a.row(2 * k) = r1 / r1.norm();
    a.row(2 * k + 1) = r2 / r2.norm();
  }
  // Conditioned by the scene's scale: the homogeneous coordinate is taken in metres-like units.
  const double scale = 1000.0;
  a.col(3) *= scale;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
  const Eigen::Vector4d x = svd.matrixV().col(3);
  return x.head<3>() / (x[3] * scale);
}

double ReprojectionRms(const Camera& cam, const std::vector<Eigen::Vector3d>& points,
                       const std::vector<Eigen::Vector2d>& pixels) {
  double sum = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!cam.InFront(points[i])) return std::numeric_limits<double>::infinity();
    sum += (cam.Project(points[i]) - pixels[i]).squaredNorm();
  }
  return std::sqrt(sum / points.size());
}

}  // namespace

StillBoard MergeStillBoard(const std::vector<std::vector<Eigen::Vector2d>>& detections,
                           const BoardSpec& spec, const std::string& source, double max_motion_px) {
  if (detections.empty())
    throw InputError(source, "", "the board (" + ToString(spec) + ") was not found in any frame");
  std::vector<std::vector<Eigen::Vector2d>> agreed;
  for (const auto& d : detections) {
    std::vector<Eigen::Vector2d> best;
    double best_distance = std::numeric_limits<double>::infinity();
    for (BoardRelabel how : kAllRelabels) {
      auto r = Relabel(d, spec, how);
      const double dist = agreed.empty() ? 0.0 : MeanDistance(r, agreed[0]);
      if (dist < best_distance) best_distance = dist, best = std::move(r);
      if (agreed.empty()) break;
    }
    agreed.push_back(std::move(best));
  }
  StillBoard out;
  out.detections = static_cast<int>(agreed.size());
  out.corners.assign(spec.num_corners(), Eigen::Vector2d::Zero());
  for (const auto& d : agreed)
    for (int k = 0; k < spec.num_corners(); ++k) out.corners[k] += d[k] / agreed.size();
  for (const auto& d : agreed)
    for (int k = 0; k < spec.num_corners(); ++k)
      out.motion_px = std::max(out.motion_px, (d[k] - out.corners[k]).norm());
  if (out.motion_px > max_motion_px) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "the board's corners move by up to %.1f px between the %d frames where it was "
                  "found (at most %.1f px allowed): a floor board and its camera must stay still",
                  out.motion_px, out.detections, max_motion_px);
    throw InputError(source, "", buf);
  }
  return out;
}

// ---- intrinsics ---------------------------------------------------------------------------

std::vector<int> SelectSpreadViews(const std::vector<std::vector<Eigen::Vector2d>>& views,
                                   const BoardSpec& spec, int width, int height, int max_views) {
  const int n = static_cast<int>(views.size());
  std::vector<int> all(n);
  for (int i = 0; i < n; ++i) all[i] = i;
  if (n <= max_views) return all;
  // Features: board centre in image fractions, apparent size (log), and the log ratios of
  // opposite sides (how the board is tilted about either of its axes).
  const double diagonal = std::hypot(width, height);
  std::vector<Eigen::Matrix<double, 5, 1>> f(n);
  std::vector<double> area(n);
  for (int i = 0; i < n; ++i) {
    const auto& c = views[i];
    const Eigen::Vector2d p00 = c[0], p10 = c[spec.cols - 1], p01 = c[(spec.rows - 1) * spec.cols],
                          p11 = c.back();
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    for (const auto& p : c) centre += p / c.size();
    auto cross = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
      return a.x() * b.y() - a.y() * b.x();
    };
    area[i] = 0.5 * std::abs(cross(p11 - p00, p01 - p10));
    const double top = (p10 - p00).norm(), bottom = (p11 - p01).norm();
    const double left = (p01 - p00).norm(), right = (p11 - p10).norm();
    f[i] << centre.x() / width, centre.y() / height,
        0.5 * std::log(std::max(area[i], 1.0) / (diagonal * diagonal)),
        std::log(std::max(top, 1e-6) / std::max(bottom, 1e-6)),
        std::log(std::max(left, 1e-6) / std::max(right, 1e-6));
  }
  std::vector<int> chosen{
      static_cast<int>(std::max_element(area.begin(), area.end()) - area.begin())};
  std::vector<double> nearest(n, std::numeric_limits<double>::infinity());
  while (static_cast<int>(chosen.size()) < max_views) {
    const int last = chosen.back();
    int best = -1;
    for (int i = 0; i < n; ++i) {
      nearest[i] = std::min(nearest[i], (f[i] - f[last]).norm());
      if (best < 0 || nearest[i] > nearest[best]) best = i;
    }
    if (nearest[best] <= 0) break;  // only repeats left
    chosen.push_back(best);
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

IntrinsicsCalibration CalibrateIntrinsics(const std::vector<std::vector<Eigen::Vector2d>>& views,
                                          const BoardSpec& spec, int width, int height,
                                          const std::string& name, const std::string& source,
                                          const IntrinsicsOptions& options) {
  if (views.size() < 3)
    throw InputError(source, "",
                     "the board was found in " + std::to_string(views.size()) +
                         " frames; intrinsics need at least 3 views (10 or more, at varied "
                         "positions and tilts, are advisable)");
  const std::vector<int> chosen =
      SelectSpreadViews(views, spec, width, height, std::max(3, options.max_views));
  std::vector<cv::Point3f> board;
  for (const auto& p : BoardObjectPoints(spec))
    board.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), 0.f);
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image;
  for (int v : chosen) {
    object.push_back(board);
    std::vector<cv::Point2f> pts;
    for (const auto& p : views[v])
      pts.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
    image.push_back(std::move(pts));
  }
  int flags = 0;
  if (options.fix_k3 || chosen.size() < 8) flags |= cv::CALIB_FIX_K3;
  cv::Mat k, dist, std_intrinsics, std_extrinsics, per_view;
  std::vector<cv::Mat> rvecs, tvecs;
  const double rms = cv::calibrateCamera(
      object, image, cv::Size(width, height), k, dist, rvecs, tvecs, std_intrinsics, std_extrinsics,
      per_view, flags,
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-12));
  Eigen::Matrix3d km;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) km(r, c) = k.at<double>(r, c);
  Distortion d;
  d.k1 = dist.at<double>(0), d.k2 = dist.at<double>(1), d.p1 = dist.at<double>(2),
  d.p2 = dist.at<double>(3), d.k3 = dist.total() > 4 ? dist.at<double>(4) : 0.0;
  IntrinsicsCalibration out{
      Camera(name, width, height, km, d, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()),
      rms,
      chosen,
      {},
      {}};
  for (int i = 0; i < per_view.rows; ++i) out.view_rms_px.push_back(per_view.at<double>(i));
  for (int i = 0; i < std::min(9, std_intrinsics.rows); ++i)
    out.std_dev.push_back(std_intrinsics.at<double>(i));
  return out;
}

// ---- extrinsics ---------------------------------------------------------------------------

FloorBoardCamera CameraOnFloorBoard(const Camera& intrinsics,
                                    const std::vector<Eigen::Vector2d>& corners,
                                    const BoardSpec& spec) {
  FloorBoardCamera out{intrinsics, EstimateBoardPose(intrinsics, corners, spec)};
  out.camera.SetPose(out.pose.rotation, out.pose.translation);
  return out;
}

// ---- checks -------------------------------------------------------------------------------

FloorBoardCheck CheckBoardOnFloor(const Camera& camera, const std::vector<Eigen::Vector2d>& corners,
                                  const BoardSpec& spec, const std::string& source) {
  FloorBoardCheck out;
  out.corners = spec.num_corners();
  out.camera_centre = camera.Centre();
  const BoardPose pose = EstimateBoardPose(camera, corners, spec);
  out.pose_rms_px = pose.rms_px;
  const Eigen::Vector3d normal = camera.rotation().transpose() * pose.rotation.col(2);
  out.tilt_deg = std::acos(std::min(1.0, std::abs(normal.z()))) * 180.0 / std::numbers::pi;

  std::vector<Eigen::Vector3d> floor;
  int missed = 0;
  for (const auto& px : corners) {
    const Ray ray = camera.RayThrough(px);
    const double s = std::abs(ray.direction.z()) > 1e-12 ? -ray.origin.z() / ray.direction.z() : -1;
    if (!(s > 0)) ++missed;
    floor.push_back(ray.At(std::max(s, 0.0)));
  }
  if (missed > 0)
    throw InputError(source, "",
                     std::to_string(missed) + " of " + std::to_string(corners.size()) +
                         " rays through the board's corners do not meet the calibration's z = 0 "
                         "plane in front of the camera: its z = 0 is not the plane the board "
                         "lies on");
  const std::vector<double> squares = SquareSizes(floor, spec);
  double sum = 0;
  out.square_min_mm = std::numeric_limits<double>::infinity();
  for (double s : squares) {
    sum += s;
    out.square_min_mm = std::min(out.square_min_mm, s);
    out.square_max_mm = std::max(out.square_max_mm, s);
  }
  out.square_mean_mm = sum / squares.size();
  out.scale_error = out.square_mean_mm / spec.square_mm - 1.0;

  // The true-size board laid onto the measured points: orthogonal Procrustes in the plane
  // (a reflection allowed: a board labelled with its z down is the same board).
  const std::vector<Eigen::Vector3d> board = BoardObjectPoints(spec);
  Eigen::Vector2d mb = Eigen::Vector2d::Zero(), mf = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < board.size(); ++i) {
    mb += board[i].head<2>() / board.size();
    mf += floor[i].head<2>() / board.size();
  }
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (std::size_t i = 0; i < board.size(); ++i)
    cov += (floor[i].head<2>() - mf) * (board[i].head<2>() - mb).transpose();
  Eigen::JacobiSVD<Eigen::Matrix2d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix2d rot = svd.matrixU() * svd.matrixV().transpose();
  std::vector<Eigen::Vector3d> laid;
  for (const auto& b : board) {
    const Eigen::Vector2d p = rot * (b.head<2>() - mb) + mf;
    laid.emplace_back(p.x(), p.y(), 0.0);
  }
  out.reprojection_rms_px = ReprojectionRms(camera, laid, corners);
  return out;
}

TriangulatedBoard TriangulateBoard(const Rig& rig,
                                   const std::vector<std::vector<Eigen::Vector2d>>& corners,
                                   const BoardSpec& spec, const std::string& source) {
  UMBRA_CHECK(corners.size() == rig.size(), "one corner list per camera");
  TriangulatedBoard out;
  std::string found;
  for (std::size_t i = 0; i < rig.size(); ++i)
    if (!corners[i].empty()) {
      UMBRA_CHECK(static_cast<int>(corners[i].size()) == spec.num_corners(), "corner count");
      out.cameras.push_back(static_cast<int>(i));
      found += (found.empty() ? "" : ", ") + rig[i].name();
    }
  if (out.cameras.size() < 2)
    throw InputError(source, "",
                     "the board was found by " + std::to_string(out.cameras.size()) + " camera(s)" +
                         (found.empty() ? "" : " (" + found + ")") +
                         "; at least two must see it to place it in the rig's world");
  const int n = spec.num_corners();
  // Undistorted normalised coordinates of every camera's corners, per labelling.
  auto normalised = [&](int cam, const std::vector<Eigen::Vector2d>& px) {
    std::vector<Eigen::Vector2d> out_n;
    for (const auto& p : px) out_n.push_back(rig[cam].Undistort(p));
    return out_n;
  };
  const int first = out.cameras[0];
  const std::vector<Eigen::Vector2d> first_n = normalised(first, corners[first]);
  std::vector<std::vector<Eigen::Vector2d>> labelled(rig.size()), labelled_n(rig.size());
  labelled[first] = corners[first];
  labelled_n[first] = first_n;
  out.relabel.push_back(BoardRelabel::kIdentity);
  for (std::size_t k = 1; k < out.cameras.size(); ++k) {
    const int cam = out.cameras[k];
    double best = std::numeric_limits<double>::infinity();
    for (BoardRelabel how : kAllRelabels) {
      const auto px = Relabel(corners[cam], spec, how);
      const auto nn = normalised(cam, px);
      std::vector<Eigen::Vector3d> pts;
      for (int c = 0; c < n; ++c)
        pts.push_back(Triangulate({&rig[first], &rig[cam]}, {first_n[c], nn[c]}));
      const double e = std::max(ReprojectionRms(rig[first], pts, corners[first]),
                                ReprojectionRms(rig[cam], pts, px));
      if (e < best) {
        best = e;
        labelled[cam] = px;
        labelled_n[cam] = nn;
        if (out.relabel.size() == k)
          out.relabel.push_back(how);
        else
          out.relabel[k] = how;
      }
    }
  }
  std::vector<const Camera*> cams;
  for (int c : out.cameras) cams.push_back(&rig[c]);
  for (int c = 0; c < n; ++c) {
    std::vector<Eigen::Vector2d> rays;
    for (int cam : out.cameras) rays.push_back(labelled_n[cam][c]);
    out.points.push_back(Triangulate(cams, rays));
  }
  for (int cam : out.cameras)
    out.camera_rms_px.push_back(ReprojectionRms(rig[cam], out.points, labelled[cam]));
  const std::vector<double> squares = SquareSizes(out.points, spec);
  double sum = 0;
  out.square_min = std::numeric_limits<double>::infinity();
  for (double s : squares) {
    sum += s;
    out.square_min = std::min(out.square_min, s);
    out.square_max = std::max(out.square_max, s);
  }
  out.square_mean = sum / squares.size();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : out.points) mean += p / n;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : out.points) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  out.normal = eig.eigenvectors().col(0);
  if (out.normal.dot(rig[first].Centre() - mean) < 0) out.normal = -out.normal;
  out.offset = -out.normal.dot(mean);
  out.plane_rms = std::sqrt(std::max(0.0, eig.eigenvalues()[0]) / n);
  return out;
}

std::vector<std::vector<Eigen::Vector2d>> AgreeWithReference(
    const Rig& reference, const std::vector<std::vector<Eigen::Vector2d>>& corners,
    const BoardSpec& spec, const std::string& source) {
  const TriangulatedBoard t = TriangulateBoard(reference, corners, spec, source);
  std::vector<std::vector<Eigen::Vector2d>> out(corners.size());
  for (std::size_t k = 0; k < t.cameras.size(); ++k)
    out[t.cameras[k]] = Relabel(corners[t.cameras[k]], spec, t.relabel[k]);
  return out;
}

}  // namespace umbra::camera
