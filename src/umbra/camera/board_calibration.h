// Camera calibration from checkerboards (thesis 4.3 assumes internal and external calibration
// "using common techniques"; these are Zhang's, through OpenCV's calib3d):
//  * intrinsics from many views of a moving board (CalibrateIntrinsics);
//  * extrinsics from one board lying on the floor, seen by cameras of known intrinsics
//    (CameraOnFloorBoard): the board's plane becomes the world's z = 0, z up, origin at the
//    board's corner 0;
//  * checks of a calibration against a board of known size: one camera and the world's z = 0
//    plane (CheckBoardOnFloor), or several cameras triangulating the corners (TriangulateBoard).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "umbra/camera/board.h"
#include "umbra/camera/camera.h"
#include "umbra/camera/rig.h"

namespace umbra::camera {

// Several detections of a board that does not move (a board on the floor) merged into one:
// each detection is relabelled to agree with the first, then the corners are averaged. Throws
// InputError(source, ...) when there is none, or when a corner moves by more than
// `max_motion_px` between detections (the board or the camera moved).
struct StillBoard {
  std::vector<Eigen::Vector2d> corners;
  int detections = 0;
  double motion_px = 0.0;  // largest distance of a detection's corner from the mean
};
StillBoard MergeStillBoard(const std::vector<std::vector<Eigen::Vector2d>>& detections,
                           const BoardSpec& spec, const std::string& source,
                           double max_motion_px = 2.0);

// ---- intrinsics ---------------------------------------------------------------------------

struct IntrinsicsOptions {
  int max_views = 30;   // the well-spread subset given to cv::calibrateCamera
  bool fix_k3 = false;  // estimate only k1, k2, p1, p2 (fewer or less varied views)
};

struct IntrinsicsCalibration {
  Camera camera;  // the intrinsics; identity pose
  double rms_px = 0.0;
  std::vector<int> views;  // indices of the views used, in the input's order
  std::vector<double> view_rms_px;
  // OpenCV's standard deviations of fx, fy, cx, cy, k1, k2, p1, p2, k3 (from the residuals).
  std::vector<double> std_dev;
};

// The views to calibrate from: farthest-point sampling in a space of where the board is in the
// image (centre), how large it appears and how it is tilted (the ratio of opposite sides), so
// that the subset covers the image and the range of tilts rather than repeating one pose.
std::vector<int> SelectSpreadViews(const std::vector<std::vector<Eigen::Vector2d>>& views,
                                   const BoardSpec& spec, int width, int height, int max_views);

// Throws InputError(source, ...) with fewer than 3 views (calibrateCamera needs them; 10 or more
// spread ones are advisable, and k3 is fixed below 8).
IntrinsicsCalibration CalibrateIntrinsics(const std::vector<std::vector<Eigen::Vector2d>>& views,
                                          const BoardSpec& spec, int width, int height,
                                          const std::string& name, const std::string& source,
                                          const IntrinsicsOptions& options = {});

// ---- extrinsics ---------------------------------------------------------------------------

struct FloorBoardCamera {
  Camera camera;  // `intrinsics` with the pose: world = board frame (z up, mm)
  BoardPose pose;
};
// The camera placed by the board on the floor it sees (EstimateBoardPose): world = board frame.
FloorBoardCamera CameraOnFloorBoard(const Camera& intrinsics,
                                    const std::vector<Eigen::Vector2d>& corners,
                                    const BoardSpec& spec);

// ---- checks -------------------------------------------------------------------------------

// One camera's calibration measured against a board lying on its world's z = 0 plane: the
// corners' rays (undistorted) meet the plane, and the distances between neighbouring points
// there are the board's squares as the calibration sees them.
struct FloorBoardCheck {
  int corners = 0;
  double square_mean_mm = 0.0;
  double square_min_mm = 0.0;
  double square_max_mm = 0.0;
  // measured / true - 1: the metric scale error of the calibration where the board lies.
  double scale_error = 0.0;
  // Angle between the board's normal (from its pose in the camera, intrinsics only) and the
  // world's z axis, in degrees: how far the world's z = 0 plane is from the board's plane.
  double tilt_deg = 0.0;
  // The board at its true size laid rigidly (rotation and shift in the plane) onto the measured
  // points, projected through the calibration: RMS distance to the detected corners.
  double reprojection_rms_px = 0.0;
  double pose_rms_px = 0.0;  // the board's best pose with the intrinsics alone (EstimateBoardPose)
  Eigen::Vector3d camera_centre = Eigen::Vector3d::Zero();  // in the calibration's world
};
// Throws InputError(source, ...) when the corners' rays do not meet the z = 0 plane in front
// of the camera (then that plane is not the floor the board lies on).
FloorBoardCheck CheckBoardOnFloor(const Camera& camera, const std::vector<Eigen::Vector2d>& corners,
                                  const BoardSpec& spec, const std::string& source);

// The board's corners triangulated from every camera that found it (linear triangulation on
// undistorted rays), in the rig's world and units.
struct TriangulatedBoard {
  std::vector<Eigen::Vector3d> points;  // corner order of the first camera that found it
  std::vector<int> cameras;             // rig indices that took part
  // Each camera's labelling of the corners relative to the first (they differ for cameras
  // looking from other sides; for half-turn-symmetric boards only the geometry tells).
  std::vector<BoardRelabel> relabel;
  std::vector<double> camera_rms_px;  // reprojection RMS per taking-part camera
  double square_mean = 0.0;           // neighbouring corner distance, world units
  double square_min = 0.0;
  double square_max = 0.0;
  // The points' best-fit plane: unit normal and offset, normal . x + offset = 0; the normal
  // points to the side of the first camera. RMS distance of the points from it.
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
  double plane_rms = 0.0;
};
// `corners[i]` are camera i's detected corners, or empty when it did not find the board. Needs
// two cameras; throws InputError(source, ...) otherwise.
TriangulatedBoard TriangulateBoard(const Rig& rig,
                                   const std::vector<std::vector<Eigen::Vector2d>>& corners,
                                   const BoardSpec& spec, const std::string& source);

// The labelling (identity or half turn) of each camera's floor-board corners that agrees with
// `reference`, a rig of the same cameras in any world, scale or origin: the one whose
// triangulation by `reference` reprojects best. For half-turn-symmetric boards seen by several
// cameras, where the images alone cannot tell. Entries for cameras without corners stay empty.
std::vector<std::vector<Eigen::Vector2d>> AgreeWithReference(
    const Rig& reference, const std::vector<std::vector<Eigen::Vector2d>>& corners,
    const BoardSpec& spec, const std::string& source);

}  // namespace umbra::camera
