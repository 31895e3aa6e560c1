// Synthetic checkerboard images for the calibration tests: a board of known geometry seen
// through a known camera (distortion included), rendered so that the true corner positions are
// known exactly.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "umbra/camera/board.h"
#include "umbra/camera/camera.h"

namespace umbra::testing {

struct BoardImageOptions {
  double blur_px = 0.6;     // Gaussian blur of the optics (sigma)
  double noise_grey = 2.0;  // sensor noise (sigma, grey levels)
  int floor_grey = 90;      // the background around the board's paper
  int supersample = 2;      // rendered at this many times the resolution, averaged down
  unsigned seed = 1;
};

// `camera` sees the board in its world pose (board frame = world frame: the camera's extrinsics
// place it). The square beyond corner 0 is black; the paper extends half a square beyond the
// outer squares. BGR, 8 bit.
cv::Mat RenderBoard(const camera::Camera& camera, const camera::BoardSpec& spec,
                    const BoardImageOptions& options = {});

// The corners' true pixels (Camera::Project of the board's object points), corner order.
std::vector<Eigen::Vector2d> TrueCorners(const camera::Camera& camera,
                                         const camera::BoardSpec& spec);

}  // namespace umbra::testing
