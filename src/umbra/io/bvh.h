// BVH (Biovision Hierarchy) motion files: reading, writing, forward kinematics, resampling.
//
// The reader accepts the dialects seen in the wild (CRLF, LF or CR line ends, tabs, any
// whitespace, any channel order, position channels on any joint, 0-6 channels per joint, several
// ROOTs, a UTF-8 BOM, blank lines between and after frames) and rejects everything else with an
// umbra::InputError naming the file, the line and what was expected.
//
// Conventions (those of the CMU conversions; 16_01_worldpos.csv is reproduced to ~1e-6):
//  - a joint's local transform is T(offset + p) * R_ch1 * R_ch2 * R_ch3, where p holds the
//    values of its position channels (zero where absent) and the rotation channels, in degrees,
//    compose in the order they are listed, each about the joint's own (already rotated) axis;
//  - the global transform is parent_global * local; world positions are in file units.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace umbra::io {

enum class BvhChannel { kXposition, kYposition, kZposition, kXrotation, kYrotation, kZrotation };

// "Xposition", ..., "Zrotation", as written in files.
std::string_view BvhChannelName(BvhChannel c);
inline bool IsRotation(BvhChannel c) { return c >= BvhChannel::kXrotation; }
// 0, 1, 2 for X, Y, Z.
inline int ChannelAxis(BvhChannel c) { return static_cast<int>(c) % 3; }

struct BvhJoint {
  std::string name;
  int parent = -1;  // index into BvhMotion::joints, -1 for a root; always less than own index
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // from the parent, in file units
  std::vector<BvhChannel> channels;                  // in file (and frame column) order
  // End sites are kept as channel-less leaf joints named "<parent>End" (the naming of
  // 16_01_worldpos.csv); a second end site of the same parent, or a clash with a real joint,
  // gets "_2", "_3", ... appended.
  bool is_end_site = false;
};

struct BvhMotion {
  // Depth-first file order: every parent precedes its children.
  std::vector<BvhJoint> joints;
  double frame_time = 0.0;  // seconds, > 0
  // rows = frames, cols = ChannelCount(); a joint's channels are contiguous, in joint order.
  Eigen::MatrixXd frames;

  // Index of the joint (or end site) called `name`, or -1.
  int FindJoint(std::string_view name) const;
  // Total number of channels = columns of `frames`.
  int ChannelCount() const;
  int FrameCount() const { return static_cast<int>(frames.rows()); }
  // The column of each joint's first channel (size joints.size()).
  std::vector<int> ChannelOffsets() const;
  // Frames per second. BVH files store the frame time rounded (0.008333, 0.0333333), so a rate
  // within 1e-4 (relative) of an integer is returned as that integer (120, 30); other rates
  // (29.97) are 1 / frame_time.
  double fps() const;
};

// Reads a BVH file. Throws umbra::InputError (file, "line N", what was expected) when the file
// is missing or unreadable, lacks HIERARCHY or MOTION, has an unknown or repeated channel name, a
// bad channel count, unbalanced braces, a duplicate joint name, a missing or non-positive frame
// time, a bad Frames: count, fewer or more frame lines than Frames: declares, a frame line with
// the wrong number of values, or a non-numeric (or non-finite) number anywhere.
BvhMotion ReadBvh(const std::filesystem::path& path);

// As ReadBvh, from text in memory; `source` names it in error messages.
BvhMotion ParseBvh(std::string_view text, const std::string& source);

// Writes `motion` as BVH (tabs, LF line ends). Numbers are printed in the shortest form that
// reads back to the identical double, so ReadBvh(WriteBvh(m)) == m exactly (end-site names
// aside, which are regenerated from the parent). Joints may be in any topological order; the
// file is written depth-first and the frame columns permuted to match. Throws
// umbra::InputError if the file cannot be written. A malformed motion (parent not before child,
// frames.cols() != ChannelCount(), an end site with channels or children) is a programming
// error and fails UMBRA_CHECK.
void WriteBvh(const std::filesystem::path& path, const BvhMotion& motion);

// Global (world-from-joint) transform of every joint and end site at `frame`
// (0 <= frame < FrameCount(), checked with UMBRA_CHECK), in file units.
std::vector<Eigen::Isometry3d> BvhGlobalTransforms(const BvhMotion& motion, int frame);

// World position of every joint and end site at `frame`: the translations of
// BvhGlobalTransforms.
std::vector<Eigen::Vector3d> BvhWorldPositions(const BvhMotion& motion, int frame);

// Resamples to `target_fps`. Output frame k is at t = k / target_fps, for
// k = 0 .. floor((n - 1) * target_fps / fps()); the source rate is fps() (so 0.008333 counts
// as exactly 120 Hz and t = 0.2 s falls exactly on frame 24). Between the two neighbouring
// frames, a joint with exactly three rotation channels (distinct axes) is interpolated by
// quaternion slerp and converted back to its own channel order, choosing among the equivalent
// Euler angle triples the one nearest the linearly interpolated angles (so angle curves stay
// continuous with the source); position channels, and the rotation channels of joints with
// fewer than three, are interpolated linearly. Samples that coincide with a source frame copy
// it exactly. Throws umbra::InputError (source "target_fps") unless target_fps is finite and
// positive.
BvhMotion Resample(const BvhMotion& motion, double target_fps);

}  // namespace umbra::io
