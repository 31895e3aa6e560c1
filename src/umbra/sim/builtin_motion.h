// Motions the capture studio generates itself, so that demos and tests need no external data.
//
// Each motion is a periodic sequence of key poses in the `tracking` parameter set (thesis
// Fig. 3.8b), interpolated by a periodic Catmull-Rom spline in parameter space, plus a pelvis
// path (circle, line or on the spot). After interpolation the pelvis height is set per frame so
// that the lowest surface vertex touches the floor z = 0 (one foot is always on the ground), and
// every pose is clamped into the joint limits. The key poses are chosen so that the motions stay
// within the biomechanical velocity limits of Table 3.4 at 25 fps (3.3.2; tested).
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "umbra/body/body_model.h"
#include "umbra/io/motion_file.h"

namespace umbra::sim {

// "walk-circle" (walking a circle of 1.5 m radius, counter-clockwise, starting at (0, -1.5 m)
// facing +x), "wave" (standing, the right arm waves), "bend" (bending down to the floor and
// back), "turn" (stepping on the spot while turning 180 deg and back), "walk-line" (walking
// along +x through the origin, from x = -2 m).
std::vector<std::string> BuiltinMotionNames();
bool IsBuiltinMotion(std::string_view name);
// Length of one natural cycle of the motion in seconds (walk-circle: one full circle).
double BuiltinMotionSeconds(std::string_view name);

struct BuiltinMotionOptions {
  double fps = 25.0;
  int start = 0;    // first frame (time start / fps)
  int frames = -1;  // < 0: one natural cycle (BuiltinMotionSeconds * fps, rounded)
  // walk-line only: the line walked, in the floor plane (mm), and the walking speed is the
  // natural one of the gait; the subject starts at `from` at time 0 and keeps walking past `to`.
  Eigen::Vector2d from{-2000.0, 0.0};
  Eigen::Vector2d to{2000.0, 0.0};
};

// The motion `name` for a subject of `shape`, in the tracking set. Throws InputError (source
// "--motion") for an unknown name (listing the known ones) or a non-positive fps.
io::Motion MakeBuiltinMotion(std::string_view name, const body::Shape& shape,
                             const BuiltinMotionOptions& options = {});

}  // namespace umbra::sim
