// Camera rig presets of the capture studio, aimed at a capture volume (thesis 4.6.1.1).
//
// World frame: x forward, y left, z up, floor z = 0, mm. A preset places each camera at a fixed
// azimuth and height around the centre of the capture volume (the axis-aligned box of all
// surface vertices of the clip plus a margin), looking at that centre, and chooses the distance
// and focal length so that all eight corners of the volume project inside the image with a
// margin of kViewMarginFraction of each side: the subject never leaves any view.
//
//   thesis-low3      3 cameras at hip height (1 m), azimuths 0, 120, 240 deg, 384x288
//   thesis-ceiling3  3 cameras in the ceiling corners (2.6 m) looking down, azimuths 35, 155,
//                    275 deg, 384x288
//   thesis-6         both sets (low first); every pair is >= 30 deg apart in azimuth and no
//                    pair is within 20 deg of opposite (4.6.1.1: "no two cameras are opposite")
//   humaneva4        4 cameras at 2 m in the corners (45, 135, 225, 315 deg), 640x480
//   kitchen4         4 ceiling cameras at 2.6 m in the corners, 384x288
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "umbra/camera/calibration_io.h"
#include "umbra/camera/rig.h"

namespace umbra::sim {

// An axis-aligned box in world coordinates (mm).
struct Volume {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();

  Eigen::Vector3d Centre() const { return 0.5 * (min + max); }
  Eigen::Vector3d Size() const { return max - min; }
  std::vector<Eigen::Vector3d> Corners() const;
  void Extend(const Eigen::Vector3d& p);
  // The box grown by `margin` on every side (the floor side is kept at or above z = 0).
  Volume Grown(double margin) const;
};

inline constexpr double kViewMarginFraction = 0.05;

std::vector<std::string> RigPresetNames();
bool IsRigPreset(std::string_view name);

// The preset `name` aimed at `volume`. `resolution` replaces the preset's image size (any size
// up to 1920x1080). Throws InputError (source "--rig") for an unknown name, listing the known
// ones, or (source "--resolution") for a size outside 16x16 .. 1920x1080.
camera::Rig MakeRigPreset(std::string_view name, const Volume& volume,
                          std::optional<camera::ImageSize> resolution = std::nullopt);

// Azimuth of a camera's centre around `centre`, degrees in [0, 360).
double CameraAzimuthDeg(const camera::Camera& camera, const Eigen::Vector3d& centre);
// Smallest angle between two azimuths, degrees in [0, 180].
double AzimuthDifferenceDeg(double a, double b);

// The smallest distance (pixels) of any projected volume corner to the image border, over all
// cameras; negative when a corner falls outside an image or behind a camera (then -1e9).
double VolumeViewMarginPx(const camera::Rig& rig, const Volume& volume);

}  // namespace umbra::sim
