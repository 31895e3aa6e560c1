#include "umbra/learn/sequence.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "umbra/body/kinematics.h"
#include "umbra/io/load_motion.h"
#include "umbra/learn/root_index.h"
#include "umbra/math/rotation.h"
#include "umbra/util/error.h"

namespace umbra::learn {
namespace {

// a + w (b - a), root rotations along the shorter way.
Eigen::VectorXd Mix(const RootIndex& root, const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                    double w) {
  Eigen::VectorXd d = b - a;
  for (int i : root.r) d[i] = math::WrapAngle(d[i]);
  Eigen::VectorXd out = a + w * d;
  for (int i : root.r) out[i] = math::WrapAngle(out[i]);
  return out;
}

}  // namespace

double Heading(const body::ParameterSet& set, const Eigen::VectorXd& pose) {
  const RootIndex root = RootIndexOf(set);
  const Eigen::Matrix3d r =
      body::PelvisBaseOrientation() *
      math::EulerTnbToMatrix({pose[root.r[0]], pose[root.r[1]], pose[root.r[2]]});
  // The pelvis's left axis stays level when the trunk bends; forward is it turned by -90 deg.
  const Eigen::Vector3d left = r.col(2);
  return std::atan2(-left.x(), left.y());
}

Eigen::VectorXd TurnAndShift(const body::ParameterSet& set, const Eigen::VectorXd& pose,
                             double angle, const Eigen::Vector2d& pivot,
                             const Eigen::Vector2d& shift) {
  const RootIndex root = RootIndexOf(set);
  Eigen::VectorXd out = pose;
  const Eigen::Matrix3d turn =
      Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d& base = body::PelvisBaseOrientation();
  const Eigen::Matrix3d r =
      base * math::EulerTnbToMatrix({pose[root.r[0]], pose[root.r[1]], pose[root.r[2]]});
  const Eigen::Vector3d e = math::MatrixToEulerTnb(base.transpose() * turn * r);
  for (int a = 0; a < 3; ++a) out[root.r[a]] = e[a];
  const Eigen::Vector2d xy(pose[root.t[0]], pose[root.t[1]]);
  const Eigen::Vector2d moved = turn.topLeftCorner<2, 2>() * (xy - pivot) + pivot + shift;
  out[root.t[0]] = moved.x();
  out[root.t[1]] = moved.y();
  return out;
}

LabelledMotion Resample(const LabelledMotion& clip, double fps) {
  UMBRA_CHECK(fps > 0 && clip.motion.fps > 0, "frame rates must be positive");
  const io::Motion& m = clip.motion;
  LabelledMotion out;
  out.name = clip.name;
  out.motion = io::ResampleMotion(m, fps);
  out.motion.first_frame = 0;
  out.labels.tracks = clip.labels.tracks;
  out.labels.labels.assign(clip.labels.tracks.size(), {});
  for (int k = 0; k < out.motion.num_frames(); ++k) {
    out.labels.frames.push_back(k);
    const double t = k * m.fps / fps;  // source frame index, fractional
    const int nearest = std::min(static_cast<int>(std::lround(t)), m.num_frames() - 1);
    for (size_t tr = 0; tr < clip.labels.tracks.size(); ++tr)
      out.labels.labels[tr].push_back(
          clip.labels.At(static_cast<int>(tr), m.first_frame + nearest));
  }
  return out;
}

LabelledMotion Concatenate(const std::vector<LabelledMotion>& clips, const ConcatOptions& options) {
  if (clips.empty()) throw InputError("--clips", "", "expected at least one clip");
  const body::ParameterSet& set = *clips[0].motion.set;
  const RootIndex root = RootIndexOf(set);
  LabelledMotion out;
  out.motion = clips[0].motion;
  out.motion.fps = options.fps;
  out.motion.first_frame = 0;
  out.motion.poses.clear();
  for (const auto& c : clips)
    for (const auto& t : c.labels.tracks)
      if (out.labels.FindTrack(t) < 0) out.labels.tracks.push_back(t);
  out.labels.labels.assign(out.labels.tracks.size(), {});
  const int blend = std::max(0, static_cast<int>(std::lround(options.blend_seconds * options.fps)));
  for (size_t c = 0; c < clips.size(); ++c) {
    out.name += (c ? "+" : "") + clips[c].name;
    LabelledMotion clip = Resample(clips[c], options.fps);
    for (auto& p : clip.motion.poses) p = clip.motion.set->ConvertTo(p, set);
    if (clip.motion.poses.empty()) continue;
    const bool joined = !out.motion.poses.empty();
    Eigen::VectorXd last, offset;
    if (joined) {
      last = out.motion.poses.back();
      const Eigen::VectorXd& first = clip.motion.poses.front();
      const double angle = math::WrapAngle(Heading(set, last) - Heading(set, first));
      const Eigen::Vector2d pivot(first[root.t[0]], first[root.t[1]]);
      const Eigen::Vector2d shift(last[root.t[0]] - pivot.x(), last[root.t[1]] - pivot.y());
      for (auto& p : clip.motion.poses) p = TurnAndShift(set, p, angle, pivot, shift);
      // What the first frame lacks of the previous clip's last pose, faded out over the blend.
      offset = Mix(root, clip.motion.poses.front(), last, 1.0) - clip.motion.poses.front();
      for (int i : root.r) offset[i] = math::WrapAngle(offset[i]);
    }
    for (int k = 0; k < clip.motion.num_frames(); ++k) {
      Eigen::VectorXd p = clip.motion.poses[k];
      if (joined && k < blend) {
        const double x = double(k) / blend;
        const double fade = 1 - x * x * (3 - 2 * x);  // 1 - smoothstep
        p += fade * offset;
        for (int i : root.r) p[i] = math::WrapAngle(p[i]);
        set.Clamp(p);
      }
      out.motion.poses.push_back(p);
      out.labels.frames.push_back(static_cast<int>(out.labels.frames.size()));
      for (size_t t = 0; t < out.labels.tracks.size(); ++t) {
        const int ct = clip.labels.FindTrack(out.labels.tracks[t]);
        out.labels.labels[t].push_back(ct < 0 ? std::string() : clip.labels.labels[ct][k]);
      }
    }
  }
  return out;
}

}  // namespace umbra::learn
