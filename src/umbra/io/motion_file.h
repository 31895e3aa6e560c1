// umbra's motion file: a parameter set, a frame rate, a subject shape and one pose vector per
// frame, as versioned JSON. Angles are stored in degrees and spine couplings as q in [0, 1], so
// the file reads like the thesis tables; in memory poses use radians (body/pose.h).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "umbra/body/body_model.h"
#include "umbra/body/pose.h"
#include "umbra/io/joint_track.h"

namespace umbra::io {

struct Motion {
  const body::ParameterSet* set = &body::ParameterSet::Tracking();
  double fps = 25.0;
  int first_frame = 0;
  body::Shape shape = body::Shape::MeanMale();
  std::vector<Eigen::VectorXd> poses;  // in `set`, internal units

  int num_frames() const { return static_cast<int>(poses.size()); }
};

// Throws InputError naming the file and the JSON key on any malformed or inconsistent content
// (unknown format or version, unknown parameter set, parameter names that do not match the set,
// a frame with the wrong length, non-positive fps, a shape of the wrong size).
Motion ReadMotion(const std::filesystem::path& path);
void WriteMotion(const std::filesystem::path& path, const Motion& motion);

// The 37 joint points of every frame (forward kinematics on the motion's own shape).
JointTrack ComputeJointTrack(const Motion& motion);

// Converts between file units (mm, deg, q) and internal units (mm, rad, q) for one set.
Eigen::VectorXd PoseToFileUnits(const body::ParameterSet& set, const Eigen::VectorXd& pose);
Eigen::VectorXd PoseFromFileUnits(const body::ParameterSet& set, const Eigen::VectorXd& values);

}  // namespace umbra::io
