// Joint positions over time in umbra's CSV format, read and written by every tool:
// one row per frame, columns `frame,time_s` then `<NAME>_x,<NAME>_y,<NAME>_z` for each point
// (thesis abbreviations, millimetres, world frame).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace umbra::io {

struct JointTrack {
  std::vector<std::string> names;           // point names, e.g. "BEC", "KO0"
  std::vector<int> frames;                  // frame numbers
  std::vector<double> times;                // seconds
  std::vector<Eigen::Matrix3Xd> positions;  // per frame, 3 x names.size(), mm

  int num_frames() const { return static_cast<int>(frames.size()); }
  // Column of a point, or -1.
  int Find(const std::string& name) const;
  void AddFrame(int frame, double time, const Eigen::Matrix3Xd& points);
};

// The names of umbra's 37 joint points (28 joint centres, then 9 end points).
std::vector<std::string> UmbraJointNames();

// Reads a joint CSV. Throws InputError naming the file, the line and what was expected (bad
// header, a column that is not <NAME>_x/_y/_z in order, a row with the wrong number of values,
// a value that is not a number).
JointTrack ReadJointTrack(const std::filesystem::path& path);
// Writes a whole track (mm with 0.01 mm resolution).
void WriteJointTrack(const std::filesystem::path& path, const JointTrack& track);

// Writes a track row by row, flushing each one, so a long run never loses finished frames.
// Opening with `append` continues an existing file whose header matches.
class JointTrackWriter {
 public:
  JointTrackWriter(const std::filesystem::path& path, std::vector<std::string> names,
                   bool append = false);
  void Write(int frame, double time, const Eigen::Matrix3Xd& points);

 private:
  std::filesystem::path path_;
  std::vector<std::string> names_;
  std::ofstream out_;
};

}  // namespace umbra::io
