// Checkerboards: their specification ("8x6:115"), finding their inner corners in an image, and
// the board's pose seen by a camera with known intrinsics. The calibration built on these
// (intrinsics, extrinsics, checks) is in board_calibration.h.
//
// Corner order: row-major, `cols` corners per row, `rows` rows; corner (i, j) is at
// (i * square, j * square, 0) in the board frame (mm). The board's z axis is x cross y.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "umbra/camera/camera.h"

namespace umbra::camera {

struct BoardSpec {
  int cols = 0;  // inner corners per row (OpenCV's pattern width)
  int rows = 0;  // rows of inner corners
  double square_mm = 0.0;

  int num_corners() const { return cols * rows; }
  // A half turn changes a square's colour parity by cols + rows: when that is even (e.g. 8x6)
  // the pattern looks the same after it, and no image can tell a corner from the opposite one.
  // OpenCV's advice is one even and one odd count (e.g. 9x6).
  bool HalfTurnSymmetric() const { return (cols + rows) % 2 == 0; }
};

// "COLSxROWS:SQUARE", e.g. "8x6:115": inner corners per row and column (each >= 2) and the
// square size in mm (> 0). Throws InputError(source, "", ...) saying what is expected.
BoardSpec ParseBoardSpec(const std::string& text, const std::string& source = "--board");
std::string ToString(const BoardSpec& spec);

// The corners in the board frame, in corner order.
std::vector<Eigen::Vector3d> BoardObjectPoints(const BoardSpec& spec);

// A relabelling of a detection: the corner that takes index (i, j). The four that keep the
// pattern's shape (rows and columns not exchanged): identity, half turn, mirror across the
// columns, mirror across the rows.
enum class BoardRelabel { kIdentity, kHalfTurn, kMirrorI, kMirrorJ };
std::vector<Eigen::Vector2d> Relabel(const std::vector<Eigen::Vector2d>& corners,
                                     const BoardSpec& spec, BoardRelabel how);

struct BoardDetection {
  std::vector<Eigen::Vector2d> corners;  // pixels, corner order
  // How they were found: "opencv" (cv::findChessboardCorners on the image), "rectified"
  // (the same on a perspective-rectified, enlarged view of a bright board-shaped region) or
  // "lattice" (the black squares' centres of that view fitted to the square lattice).
  std::string method;
};

// Finds the board's inner corners to sub-pixel precision, or nullopt. OpenCV's detector is tried
// first; small, steeply foreshortened boards (a board lying on the floor seen from 3-5 m, squares
// a few pixels tall) defeat it, so bright quadrilateral regions holding dark squares are then
// rectified by a homography and searched again. Any 8-bit image (grey or BGR).
std::optional<BoardDetection> DetectBoard(const cv::Mat& image, const BoardSpec& spec);

// The board's pose in a camera of known intrinsics (cv::solvePnP on the undistorted corners):
// board -> camera, x_cam = R x_board + t (mm).
struct BoardPose {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double rms_px = 0.0;  // reprojection RMS of the corners
  // The labelling applied to the corners so that the camera sees the board from its +z side
  // (the side facing up for a board on the floor). `corners` are relabelled accordingly.
  BoardRelabel relabel = BoardRelabel::kIdentity;
  std::vector<Eigen::Vector2d> corners;
};
// `corners` in corner order. The pose ignores `camera`'s extrinsics.
BoardPose EstimateBoardPose(const Camera& camera, const std::vector<Eigen::Vector2d>& corners,
                            const BoardSpec& spec);

}  // namespace umbra::camera
