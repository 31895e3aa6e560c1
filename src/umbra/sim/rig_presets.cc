#include "umbra/sim/rig_presets.h"

#include <algorithm>
#include <cmath>

#include "umbra/math/rotation.h"
#include "umbra/util/error.h"

namespace umbra::sim {
namespace {

struct CameraSpec {
  double azimuth_deg;
  double height_mm;
};

struct Preset {
  const char* name;
  int width, height;
  std::vector<CameraSpec> cameras;
};

constexpr double kLow = 1000.0;      // hip height (4.6.1.1: "parallel to the ground plane")
constexpr double kCeiling = 2600.0;  // ceiling corners
constexpr double kHumanEva = 2000.0;

const std::vector<Preset>& Presets() {
  static const std::vector<Preset> presets = {
      {"thesis-low3", 384, 288, {{0, kLow}, {120, kLow}, {240, kLow}}},
      {"thesis-ceiling3", 384, 288, {{35, kCeiling}, {155, kCeiling}, {275, kCeiling}}},
      {"thesis-6",
       384,
       288,
       {{0, kLow}, {120, kLow}, {240, kLow}, {35, kCeiling}, {155, kCeiling}, {275, kCeiling}}},
      {"humaneva4",
       640,
       480,
       {{45, kHumanEva}, {135, kHumanEva}, {225, kHumanEva}, {315, kHumanEva}}},
      {"kitchen4", 384, 288, {{45, kCeiling}, {135, kCeiling}, {225, kCeiling}, {315, kCeiling}}},
  };
  return presets;
}

// The largest focal length (px) that keeps every corner inside the image with the margin, or
// 0 when a corner is (nearly) behind the camera.
double FittingFocal(const camera::Camera& cam, const std::vector<Eigen::Vector3d>& corners) {
  const double half_w = 0.5 * cam.width() * (1 - 2 * kViewMarginFraction);
  const double half_h = 0.5 * cam.height() * (1 - 2 * kViewMarginFraction);
  double f = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& c : corners) {
    const Eigen::Vector3d p = cam.ToCamera(c);
    if (p.z() < 200.0) return 0.0;
    if (std::abs(p.x()) > 0) f = std::min(f, half_w * p.z() / std::abs(p.x()));
    if (std::abs(p.y()) > 0) f = std::min(f, half_h * p.z() / std::abs(p.y()));
  }
  return f;
}

}  // namespace

std::vector<Eigen::Vector3d> Volume::Corners() const {
  std::vector<Eigen::Vector3d> c;
  for (int i = 0; i < 8; ++i)
    c.emplace_back(i & 1 ? max.x() : min.x(), i & 2 ? max.y() : min.y(), i & 4 ? max.z() : min.z());
  return c;
}

void Volume::Extend(const Eigen::Vector3d& p) {
  min = min.cwiseMin(p);
  max = max.cwiseMax(p);
}

Volume Volume::Grown(double margin) const {
  Volume v{min - Eigen::Vector3d::Constant(margin), max + Eigen::Vector3d::Constant(margin)};
  v.min.z() = std::max(v.min.z(), std::min(0.0, min.z()));
  return v;
}

std::vector<std::string> RigPresetNames() {
  std::vector<std::string> names;
  for (const Preset& p : Presets()) names.push_back(p.name);
  return names;
}

bool IsRigPreset(std::string_view name) {
  for (const Preset& p : Presets())
    if (name == p.name) return true;
  return false;
}

camera::Rig MakeRigPreset(std::string_view name, const Volume& volume,
                          std::optional<camera::ImageSize> resolution) {
  const Preset* preset = nullptr;
  for (const Preset& p : Presets())
    if (name == p.name) preset = &p;
  if (!preset) {
    std::string known;
    for (const std::string& n : RigPresetNames()) known += (known.empty() ? "" : ", ") + n;
    throw InputError("--rig", std::string(name),
                     "not a rig preset (" + known + ") and not a calibration file or folder");
  }
  int width = preset->width, height = preset->height;
  if (resolution) {
    if (resolution->width < 16 || resolution->height < 16 || resolution->width > 1920 ||
        resolution->height > 1080)
      throw InputError("--resolution",
                       std::to_string(resolution->width) + "x" + std::to_string(resolution->height),
                       "expected a size from 16x16 up to 1920x1080");
    width = resolution->width;
    height = resolution->height;
  }
  const Eigen::Vector3d centre = volume.Centre();
  const std::vector<Eigen::Vector3d> corners = volume.Corners();
  double radius = 0;  // horizontal reach of the volume from its centre
  for (const Eigen::Vector3d& c : corners) radius = std::max(radius, (c - centre).head<2>().norm());
  // Focal lengths below this would mean a horizontal field of view over 90 deg.
  const double min_focal = 0.5 * width;
  camera::Rig rig;
  int index = 1;
  for (const CameraSpec& spec : preset->cameras) {
    const double az = math::DegToRad(spec.azimuth_deg);
    const Eigen::Vector2d dir(std::cos(az), std::sin(az));
    double distance = std::max(3000.0, radius + 1500.0);
    for (int attempt = 0;; ++attempt) {
      const Eigen::Vector3d eye(centre.x() + distance * dir.x(), centre.y() + distance * dir.y(),
                                spec.height_mm);
      const std::string cam_name = "cam" + std::to_string(index);
      camera::Camera probe =
          camera::Camera::LookAt(cam_name, width, height, 1000.0, eye, centre, {0, 0, 1});
      const double f = FittingFocal(probe, corners);
      if (f >= min_focal || attempt >= 60) {
        UMBRA_CHECK(f > 0, "capture volume too large for the rig preset");
        rig.Add(camera::Camera::LookAt(cam_name, width, height, f, eye, centre, {0, 0, 1}));
        break;
      }
      distance *= 1.1;
    }
    ++index;
  }
  return rig;
}

double CameraAzimuthDeg(const camera::Camera& camera, const Eigen::Vector3d& centre) {
  const Eigen::Vector3d d = camera.Centre() - centre;
  double a = math::RadToDeg(std::atan2(d.y(), d.x()));
  if (a < 0) a += 360.0;
  return a;
}

double AzimuthDifferenceDeg(double a, double b) {
  double d = std::fmod(std::abs(a - b), 360.0);
  return d > 180.0 ? 360.0 - d : d;
}

double VolumeViewMarginPx(const camera::Rig& rig, const Volume& volume) {
  double margin = std::numeric_limits<double>::infinity();
  for (const camera::Camera& cam : rig) {
    for (const Eigen::Vector3d& c : volume.Corners()) {
      if (!cam.Projectable(c)) return -1e9;
      const Eigen::Vector2d px = cam.Project(c);
      margin = std::min({margin, px.x() + 0.5, cam.width() - 0.5 - px.x(), px.y() + 0.5,
                         cam.height() - 0.5 - px.y()});
    }
  }
  return margin;
}

}  // namespace umbra::sim
