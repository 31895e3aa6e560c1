// Labelled motion sequences: clips loaded with their per-frame activity labels, resampled to
// one frame rate and concatenated with smooth transitions, so that activities recur (the
// material of the chapter-6 experiments).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "umbra/io/motion_file.h"
#include "umbra/learn/labels.h"

namespace umbra::learn {

struct LabelledMotion {
  std::string name;
  io::Motion motion;
  FrameLabels labels;  // frames motion.first_frame .. + num_frames() - 1 (may have no tracks)
};

// The motion at `fps` (io::ResampleMotion), frames renumbered from 0. Labels follow the nearest
// source frame.
LabelledMotion Resample(const LabelledMotion& clip, double fps);

struct ConcatOptions {
  double fps = 25.0;
  // Each clip blends in from the previous clip's last pose over this time: the root-relative
  // parameters are interpolated (smoothstep), while the root follows the new clip, moved and
  // turned about the vertical so that it starts where and facing as the previous clip ended.
  double blend_seconds = 0.5;
};

// Clips in order (each resampled to options.fps and converted to the first clip's parameter
// set; the shape is the first clip's), labels kept per frame (blend frames take the new
// clip's labels), frames numbered from 0.
LabelledMotion Concatenate(const std::vector<LabelledMotion>& clips, const ConcatOptions& options);

// The pelvis's heading (rotation about the vertical, radians) and floor position of a pose.
double Heading(const body::ParameterSet& set, const Eigen::VectorXd& pose);
// Turns a pose about the vertical axis through `pivot` (mm, floor plane) by `angle`, then
// shifts it by `shift` (mm).
Eigen::VectorXd TurnAndShift(const body::ParameterSet& set, const Eigen::VectorXd& pose,
                             double angle, const Eigen::Vector2d& pivot,
                             const Eigen::Vector2d& shift);

}  // namespace umbra::learn
