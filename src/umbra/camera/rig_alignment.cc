#include "umbra/camera/rig_alignment.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "umbra/util/error.h"

namespace umbra::camera {
namespace {

// Room-sized limits (mm): beyond them the calibration is in other units or not a studio.
constexpr double kMaxHeightMm = 10000.0;
constexpr double kLowHeightMm = 300.0;
constexpr double kMinDiameterMm = 500.0;
constexpr double kMaxDiameterMm = 30000.0;
// Cameras look down or level at the subject; most of them looking up by more than this means
// the plane they stand above is not the floor (a ceiling, a wall).
constexpr double kMaxMedianElevationDeg = 10.0;

std::string Fmt(const char* format, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, a);
  return buf;
}

double Diameter(const Rig& rig) {
  double d = 0;
  for (std::size_t i = 0; i < rig.size(); ++i)
    for (std::size_t j = i + 1; j < rig.size(); ++j)
      d = std::max(d, (rig[i].Centre() - rig[j].Centre()).norm());
  return d;
}

std::string Metres(double mm) { return Fmt("%.2f m", mm / 1000.0); }

}  // namespace

double GuessUnitScale(const Rig& calibration) {
  const double d = Diameter(calibration);
  return d >= kMinDiameterMm / 1000.0 && d <= kMaxDiameterMm / 1000.0 ? 1000.0 : 1.0;
}

Camera TransformCamera(const Camera& camera, const WorldTransform& t) {
  // x_cam (mm) = scale * (R x_cal + t_cal) with x_cal = rotation^T (x_umbra - translation) / scale.
  const Eigen::Matrix3d r = camera.rotation() * t.rotation.transpose();
  const Eigen::Vector3d tr = t.scale * camera.translation() - r * t.translation;
  Camera out = camera;
  out.SetPose(r, tr);
  return out;
}

Rig TransformRig(const Rig& rig, const WorldTransform& t) {
  std::vector<Camera> cams;
  for (const Camera& c : rig) cams.push_back(TransformCamera(c, t));
  return Rig(std::move(cams));
}

RigGeometry MeasureRig(const Rig& rig, double person_height_mm, const std::string& source,
                       std::vector<std::string>* warnings) {
  RigGeometry g;
  const int n = static_cast<int>(rig.size());
  if (n < 2)
    throw InputError(source, "",
                     "a capture needs at least two cameras (the thesis assumes three or more); "
                     "this rig has " +
                         std::to_string(n));
  for (const Camera& c : rig) {
    g.heights_mm.push_back(c.Centre().z());
    g.elevation_deg.push_back(std::asin(std::clamp(c.ViewDirection().z(), -1.0, 1.0)) * 180 /
                              std::numbers::pi);
  }
  g.diameter_mm = Diameter(rig);
  for (int i = 0; i < n; ++i) {
    if (g.heights_mm[i] > kMaxHeightMm)
      throw InputError(source, "camera " + rig[i].name(),
                       "is " + Metres(g.heights_mm[i]) +
                           " above the floor: more than a room allows (10 m). Is the "
                           "calibration in millimetres? (umbra reads translations in mm)");
    if (g.heights_mm[i] < kLowHeightMm && warnings)
      warnings->push_back("camera " + rig[i].name() + " is only " + Metres(g.heights_mm[i]) +
                          " above the floor");
  }
  if (g.diameter_mm < kMinDiameterMm || g.diameter_mm > kMaxDiameterMm)
    throw InputError(source, "",
                     "the cameras are at most " + Metres(g.diameter_mm) +
                         " apart: a studio rig spans 0.5-30 m. The calibration's metric scale is "
                         "wrong (umbra reads translations in mm)");
  std::vector<double> elevation = g.elevation_deg;
  std::nth_element(elevation.begin(), elevation.begin() + n / 2, elevation.end());
  if (elevation[n / 2] > kMaxMedianElevationDeg)
    throw InputError(source, "",
                     "with every camera above the floor plane, most cameras look upwards (median " +
                         Fmt("%.0f", elevation[n / 2]) +
                         " deg above the horizontal): that plane is not the floor (a ceiling?). "
                         "Give a board clip lying on the floor (--board-video)");

  // The floor region: around the cameras and where their optical axes meet the floor, plus 1 m.
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  auto extend = [&](const Eigen::Vector2d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  for (const Camera& c : rig) {
    extend(c.Centre().head<2>());
    const Eigen::Vector3d d = c.ViewDirection();
    if (d.z() < -1e-3) extend((c.Centre() + d * (-c.Centre().z() / d.z())).head<2>());
  }
  lo -= Eigen::Vector2d(1000, 1000);
  hi += Eigen::Vector2d(1000, 1000);
  const double step = std::max(100.0, (hi - lo).maxCoeff() / 300.0);
  const int nx = static_cast<int>((hi.x() - lo.x()) / step) + 1;
  const int ny = static_cast<int>((hi.y() - lo.y()) / step) + 1;
  constexpr int kColumnPoints = 7;
  std::vector<int> column_count(static_cast<std::size_t>(nx) * ny, 0);
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix) {
      const Eigen::Vector2d xy = lo + step * Eigen::Vector2d(ix, iy);
      int whole = 0;
      for (const Camera& c : rig) {
        bool all = true;
        for (int k = 0; k < kColumnPoints && all; ++k) {
          const Eigen::Vector3d p(xy.x(), xy.y(), person_height_mm * k / (kColumnPoints - 1));
          all = c.Projectable(p) && c.InImage(c.Project(p));
        }
        whole += all;
      }
      column_count[iy * nx + ix] = whole;
      for (int k = 0; k <= 8; ++k) {
        const Eigen::Vector3d p(xy.x(), xy.y(), 250.0 * k);
        int seen = 0;
        for (const Camera& c : rig) seen += c.Projectable(p) && c.InImage(c.Project(p));
        g.point_cameras = std::max(g.point_cameras, seen);
      }
    }
  g.column_cameras = *std::max_element(column_count.begin(), column_count.end());
  int cells = 0;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix)
      if (g.column_cameras > 0 && column_count[iy * nx + ix] == g.column_cameras) {
        ++cells;
        centre += lo + step * Eigen::Vector2d(ix, iy);
      }
  if (cells > 0) g.column_centre = Eigen::Vector3d(centre.x() / cells, centre.y() / cells, 0.0);
  g.column_area_m2 = cells * step * step / 1e6;
  if (g.point_cameras < 2)
    throw InputError(source, "",
                     "no common field of view: no point from the floor to 2 m above it (" +
                         Fmt("%.0f", (hi.x() - lo.x()) / 1000) + " x " +
                         Fmt("%.0f", (hi.y() - lo.y()) / 1000) +
                         " m around the cameras) is seen by two cameras. The calibrations do not "
                         "describe cameras looking at one place (another rig's file, or a world "
                         "that differs between cameras?)");
  const int wanted = std::min(3, n);
  if (g.column_cameras < wanted && warnings)
    warnings->push_back("no place on the floor where a " + Metres(person_height_mm) +
                        " column is seen whole by " + std::to_string(wanted) +
                        " cameras (the most is " + std::to_string(g.column_cameras) +
                        "): a standing person will be cut off in some views");
  return g;
}

RigAlignment AlignRig(const Rig& calibration, const AlignOptions& options,
                      const std::string& source) {
  RigAlignment out;
  const int n = static_cast<int>(calibration.size());
  if (n < 2)
    throw InputError(source, "",
                     "a capture needs at least two cameras (the thesis assumes three or more); "
                     "this rig has " +
                         std::to_string(n));
  // Units: a rig a few units across is in metres.
  double scale = options.scale;
  if (!(scale > 0)) {
    scale = GuessUnitScale(calibration);
    if (scale != 1.0)
      out.notes.push_back("the cameras are at most " + Fmt("%.3g", Diameter(calibration)) +
                          " units apart: read the calibration as metres, converted to mm");
  }
  Plane floor;
  out.floor_source = options.floor ? "board" : "calibration z = 0";
  if (options.floor) floor = *options.floor;
  const double norm = floor.normal.norm();
  UMBRA_CHECK(norm > 0, "floor normal must not be zero");
  floor.normal /= norm;
  floor.offset /= norm;

  // Up: the side of the floor plane where the cameras are.
  std::vector<std::string> above, below;
  std::string heights;
  for (const Camera& c : calibration) {
    const double h = floor.normal.dot(c.Centre()) + floor.offset;
    (h > 0 ? above : below).push_back(c.name());
    heights += (heights.empty() ? "" : ", ") + c.name() + " " + Fmt("%.4g", h);
  }
  const std::string plane_name = options.floor ? std::string("the board's plane")
                                               : std::string("the calibration's z = 0 plane");
  if (!above.empty() && !below.empty()) {
    std::string a, b;
    for (const auto& s : above) a += (a.empty() ? "" : ", ") + s;
    for (const auto& s : below) b += (b.empty() ? "" : ", ") + s;
    throw InputError(source, "",
                     "cameras on both sides of " + plane_name + " (" + a + " on one, " + b +
                         " on the other; signed heights " + heights +
                         "), so it cannot be the floor they stand above." +
                         (options.floor ? std::string(" Are the calibrations in one world?")
                                        : std::string(" Give a clip of a board lying on the "
                                                      "floor (--board-video, --board) so that "
                                                      "umbra finds the floor")));
  }
  if (above.empty()) {
    floor.normal = -floor.normal;
    floor.offset = -floor.offset;
  }

  const Eigen::Vector3d up = floor.normal;
  Eigen::Vector3d reference = Eigen::Vector3d::UnitX();
  if (std::abs(reference.dot(up)) > 0.9) reference = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d x = (reference - reference.dot(up) * up).normalized();
  const Eigen::Vector3d y = up.cross(x);
  out.transform.rotation.row(0) = x.transpose();
  out.transform.rotation.row(1) = y.transpose();
  out.transform.rotation.row(2) = up.transpose();
  out.transform.scale = scale;
  // The calibration's origin dropped onto the floor becomes umbra's origin.
  const Eigen::Vector3d origin = -floor.offset * up;
  out.transform.translation = -scale * (out.transform.rotation * origin);
  // Which of the calibration's axes was (nearest to) up, and how far from it up is.
  int axis = 2;
  for (int a = 0; a < 3; ++a)
    if (std::abs(up[a]) > std::abs(up[axis]) + 1e-9) axis = a;
  const char* names[] = {"x", "y", "z"};
  if (axis == 2 && up.z() < 0)
    out.notes.push_back(
        "the calibration's z pointed down (the cameras are below its z = 0): "
        "turned the world over");
  else if (axis != 2)
    out.notes.push_back(std::string("the calibration's up was its ") + (up[axis] < 0 ? "-" : "+") +
                        names[axis] + ": turned the world so that it is umbra's z");
  const double tilt = std::acos(std::min(1.0, std::abs(up[axis]))) * 180 / std::numbers::pi;
  if (tilt > 0.05)
    out.notes.push_back("tilted the world by " + Fmt("%.1f", tilt) + " deg to level " + plane_name);
  const double shift = std::abs(floor.offset) * scale;
  if (options.floor && shift > 0.5)
    out.notes.push_back("moved the world by " + Fmt("%.0f", shift) + " mm to put " + plane_name +
                        " at z = 0");
  // Round-off of the construction, not a shift.
  for (int i = 0; i < 3; ++i)
    if (std::abs(out.transform.translation[i]) < 1e-9) out.transform.translation[i] = 0.0;
  out.rig = TransformRig(calibration, out.transform);
  out.geometry = MeasureRig(out.rig, options.person_height_mm, source, &out.warnings);
  return out;
}

}  // namespace umbra::camera
