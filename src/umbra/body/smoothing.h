// Temporal smoothing of posture sequences (thesis 3.4, Eq. 3.29-3.43).
//
// Joint angles are not smoothed directly (changes would accumulate along the kinematic chain).
// Instead every part coordinate system (PCS) is averaged over a Gaussian temporal window in
// world space (Eq. 3.30/3.31), and the angles are refitted to the mean PCS by the recursive
// analytic approximation of Eq. 3.32-3.43, which keeps the inner shape (T, P', P'') fixed.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "umbra/body/body_model.h"
#include "umbra/body/pose.h"

namespace umbra::body {

struct SmoothingOptions {
  // Frames in the temporal window W_t, centred on the current frame; odd, >= 1 (thesis: 5).
  int window = 5;
  // Standard deviation of the Gaussian weights, in frames (> 0). The weights are normalised to
  // sum 1 over the window, and renormalised where the window is truncated at sequence ends.
  double sigma_frames = 1.0;
  // After Euler extraction (Eq. 3.37-3.42), re-fit the free axes of parts with fixed axes
  // (min = max = 0) or active limits so that the part's orientation is closest (Frobenius) to
  // Q of Eq. 3.35. When false, fixed axes are simply zeroed and the rest clamped (the cheaper
  // approximation; smoothing_test.cc measures the difference).
  bool refit_free_axes = true;
};

// Smooths a sequence of poses of `model`. Returns one pose per input pose, each within the
// absolute limits of Table 3.1 (fixed axes exactly 0, pelvis rotations wrapped into (-pi, pi]).
// A constant sequence is returned unchanged (up to rounding). Throws InputError on invalid
// options.
std::vector<PoseAngles> SmoothPoses(const BodyModel& model, const std::vector<PoseAngles>& poses,
                                    const SmoothingOptions& options = {});

// The same on pose vectors of `set`: ToAngles, smoothing, FromAngles (spine groups fitted by
// least squares), Clamp. The refit treats only the set's axes as free; the others are held at
// their value in the set's null pose.
std::vector<Eigen::VectorXd> SmoothPoseVectors(const BodyModel& model, const ParameterSet& set,
                                               const std::vector<Eigen::VectorXd>& vectors,
                                               const SmoothingOptions& options = {});

}  // namespace umbra::body
