#include "umbra/eval/head_orientation.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>

#include "umbra/util/error.h"

namespace umbra::eval {
namespace {

struct HeadColumns {
  int head, top, left_eye, right_eye;
};

HeadColumns Columns(const io::JointTrack& t, const std::string& source) {
  HeadColumns c{t.Find("KO"), t.Find("KO0"), t.Find("KO00"), t.Find("KO000")};
  if (c.head < 0 || c.top < 0 || c.left_eye < 0 || c.right_eye < 0)
    throw InputError(source, "", "the head orientation needs the points KO, KO0, KO00 and KO000");
  return c;
}

Eigen::Matrix3d HeadFrame(const Eigen::Matrix3Xd& p, const HeadColumns& c) {
  const Eigen::Vector3d x = (p.col(c.left_eye) - p.col(c.right_eye)).normalized();
  Eigen::Vector3d z = p.col(c.top) - p.col(c.head);
  z = (z - z.dot(x) * x).normalized();
  Eigen::Matrix3d r;
  r << x, z.cross(x), z;
  return r;
}

}  // namespace

HeadOrientationSummary CompareHeadOrientation(const io::JointTrack& truth,
                                              const io::JointTrack& estimate,
                                              const std::string& truth_name,
                                              const std::string& estimate_name) {
  const HeadColumns ct = Columns(truth, truth_name), ce = Columns(estimate, estimate_name);
  std::map<int, int> truth_row;
  for (int i = 0; i < truth.num_frames(); ++i) truth_row[truth.frames[i]] = i;
  HeadOrientationSummary s;
  for (int i = 0; i < estimate.num_frames(); ++i) {
    const auto it = truth_row.find(estimate.frames[i]);
    if (it == truth_row.end()) continue;
    const Eigen::Matrix3d rel = HeadFrame(truth.positions[it->second], ct).transpose() *
                                HeadFrame(estimate.positions[i], ce);
    const double angle = Eigen::AngleAxisd(rel).angle() * 180.0 / 3.14159265358979323846;
    s.frames.push_back(estimate.frames[i]);
    s.errors_deg.push_back(angle);
  }
  if (s.frames.empty()) throw InputError(estimate_name, "", "shares no frame with " + truth_name);
  std::vector<double> sorted = s.errors_deg;
  std::sort(sorted.begin(), sorted.end());
  double sum = 0;
  for (double e : sorted) sum += e;
  s.mean_deg = sum / sorted.size();
  s.median_deg = sorted[sorted.size() / 2];
  s.max_deg = sorted.back();
  return s;
}

}  // namespace umbra::eval
