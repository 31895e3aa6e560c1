// Turning a calibration's world into umbra's (x forward, y left, z up, the floor at z = 0,
// millimetres), and refusing rigs that make no sense as a motion-capture studio.
//
// Calibrations come in any world: z down, y up, metres, the origin at some board corner. What
// every real rig has in common is used instead: every camera is above the floor, the cameras
// look down or level, and their fields of view share a volume above the floor where a person
// can stand. The floor is a plane given in the calibration's world (e.g. a board lying on it,
// board_calibration.h), or else the calibration's own z = 0 plane.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "umbra/camera/rig.h"

namespace umbra::camera {

// umbra = scale * rotation * calibration + translation (points; mm after the map).
struct WorldTransform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double scale = 1.0;

  Eigen::Vector3d Apply(const Eigen::Vector3d& p) const {
    return scale * (rotation * p) + translation;
  }
};

// The same cameras seeing the same images, with extrinsics in the transformed world:
// R' = R rotation^T, t' = scale t - R' translation.
Camera TransformCamera(const Camera& camera, const WorldTransform& transform);
Rig TransformRig(const Rig& rig, const WorldTransform& transform);

// A plane normal . x + offset = 0 in the calibration's world (normal of unit length).
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
};

struct AlignOptions {
  // The floor in the calibration's world; none: its z = 0 plane.
  std::optional<Plane> floor;
  // Calibration units -> mm. 0: 1, or 1000 when the rig's size only makes sense in metres.
  double scale = 0.0;
  // Height range a whole person occupies (mm): the common field of view is checked for
  // vertical columns from the floor to this height.
  double person_height_mm = 1800.0;
};

// Calibration units -> mm: 1000 when the camera centres are 0.5-30 units apart (a rig in
// metres), else 1.
double GuessUnitScale(const Rig& calibration);

// What the rig looks like in umbra's world.
struct RigGeometry {
  std::vector<double> heights_mm;     // camera centres above the floor
  std::vector<double> elevation_deg;  // optical axes above the horizontal (negative: down)
  double diameter_mm = 0.0;           // largest distance between two camera centres
  // The common field of view: floor positions (on a 100 mm grid) where a column from the floor
  // to person_height_mm is seen whole by `column_cameras` cameras (the most that see any
  // column), their area, and the centre of that region.
  int column_cameras = 0;
  double column_area_m2 = 0.0;
  Eigen::Vector3d column_centre = Eigen::Vector3d::Zero();
  // The most cameras that see any single point of the volume from the floor to 2 m.
  int point_cameras = 0;
};

struct RigAlignment {
  WorldTransform transform;  // calibration world -> umbra's
  Rig rig;                   // the cameras in umbra's world
  RigGeometry geometry;
  std::string floor_source;           // "board" or "calibration z = 0"
  std::vector<std::string> notes;     // what was done (turned over, unit changed, ...)
  std::vector<std::string> warnings;  // plausible but unusual
};

// Finds up (the floor normal pointing to the side of the cameras), puts the floor at z = 0 with
// the calibration's origin projected onto it as umbra's origin and its x axis (y if x is nearly
// vertical) projected onto the floor as umbra's x, converts to mm, and checks the rig. Throws
// InputError(source, ...) saying what is wrong and what to do when: cameras lie on both sides of
// the floor or on it; most cameras look upwards (the plane is not the floor); a camera is more
// than 10 m above the floor or the rig's diameter is outside 0.5-30 m (wrong units); fewer than
// 2 cameras; no point of the volume above the floor is seen by 2 cameras. Warns (in the result)
// below 0.3 m camera height, and when no person-high column is seen by min(3, cameras) cameras.
RigAlignment AlignRig(const Rig& calibration, const AlignOptions& options,
                      const std::string& source);

// The checks of AlignRig on a rig already in umbra's world (floor z = 0). Throws as AlignRig.
RigGeometry MeasureRig(const Rig& rig, double person_height_mm, const std::string& source,
                       std::vector<std::string>* warnings);

}  // namespace umbra::camera
