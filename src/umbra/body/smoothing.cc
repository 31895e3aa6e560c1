#include "umbra/body/smoothing.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "umbra/body/kinematics.h"
#include "umbra/math/rotation.h"
#include "umbra/util/error.h"

namespace umbra::body {
namespace {

using math::DegToRad;
using math::kPi;

// Same tolerance as the default of MatrixToEulerTnb: |r31| >= 1 - this is gimbal lock.
constexpr double kGimbalTolerance = 1e-9;
// Below this Frobenius residual the extracted angles already reproduce Q (rounding level).
constexpr double kExactResidual = 1e-13;

// P' and P'' of Eq. 3.2, with the pelvis base orientation in place of P' for BEC (as in
// ComputePartFrames).
struct Permutations {
  std::array<Eigen::Matrix3d, kNumParts> p1, p2;
  Permutations() {
    for (int i = 0; i < kNumParts; ++i) {
      p1[i] = PermutationMatrix(Part(i).p1);
      p2[i] = PermutationMatrix(Part(i).p2);
    }
    p1[kBEC] = PelvisBaseOrientation();
  }
};
const Permutations& Perm() {
  static const Permutations p;
  return p;
}

// Per-part constants of the refit: base rotation r~, limits of r' in radians, and which axes
// are degrees of freedom (the others are held at `fixed`).
struct PartAxes {
  Eigen::Vector3d base, lo, hi;
  Eigen::Vector3d fixed = Eigen::Vector3d::Zero();
  std::array<bool, 3> free{}, periodic{};
  bool AllFixed() const { return !free[0] && !free[1] && !free[2]; }
};
using ModelAxes = std::array<PartAxes, kNumParts>;

// The degrees of freedom of the skeleton: an axis with min = max = 0 is fixed at 0.
const ModelAxes& SkeletonAxes() {
  static const auto axes = [] {
    ModelAxes a;
    for (int p = 0; p < kNumParts; ++p) {
      const PartDefinition& d = Part(p);
      a[p].base = DegToRad(1.0) * d.base_deg;  // as in kinematics.cc
      for (int k = 0; k < 3; ++k) {
        // Converted exactly as in ParameterSet, so that clamped values compare equal.
        a[p].lo[k] = DegToRad(d.min_deg[k]);
        a[p].hi[k] = DegToRad(d.max_deg[k]);
        a[p].free[k] = d.IsFree(k);
        // A full turn of range (the pelvis, +-180 deg) is wrapped rather than clamped, as in
        // ParameterSet::Clamp.
        a[p].periodic[k] = a[p].hi[k] - a[p].lo[k] >= 2.0 * kPi - 1e-12;
      }
    }
    return a;
  }();
  return axes;
}

// The degrees of freedom of a parameter set: axes it does not move are held at their value in
// the set's null pose (0, or mid-range for an uncoupled spine group, 3.3.1).
ModelAxes SetAxes(const ParameterSet& set) {
  ModelAxes a = SkeletonAxes();
  const PoseAngles null = set.ToAngles(set.NullPose());
  std::array<std::array<bool, 3>, kNumParts> moved{};
  for (const Parameter& p : set.parameters()) {
    if (p.kind == Parameter::Kind::kRotation) moved[p.part][p.axis] = true;
    if (p.kind == Parameter::Kind::kSpine)
      for (int part : SpineGroupParts(p.group)) moved[part][p.axis] = true;
  }
  for (int part = 0; part < kNumParts; ++part) {
    for (int k = 0; k < 3; ++k) a[part].free[k] = a[part].free[k] && moved[part][k];
    a[part].fixed = null.rotation[part];
  }
  return a;
}

// Single-axis rotation about x, y or z (Eq. 3.4/3.5) and its derivative by the angle.
Eigen::Matrix3d AxisRotation(int axis, double a, bool derivative) {
  const double c = std::cos(a), s = std::sin(a);
  // Derivative of [c -s; s c] is [-s -c; c -s]; the axis' own entry 1 becomes 0.
  const double dc = derivative ? -s : c, ds = derivative ? c : s, one = derivative ? 0.0 : 1.0;
  Eigen::Matrix3d m;
  switch (axis) {
    case 0:
      m << one, 0, 0, 0, dc, -ds, 0, ds, dc;
      break;
    case 1:
      m << dc, 0, ds, 0, one, 0, -ds, 0, dc;
      break;
    default:
      m << dc, -ds, 0, ds, dc, 0, 0, 0, one;
      break;
  }
  return m;
}

// d/dr_axis of R = Rz(rb) * Ry(rn) * Rx(rt) (Eq. 3.36).
Eigen::Matrix3d EulerDerivative(const Eigen::Vector3d& r, int axis) {
  return AxisRotation(2, r[2], axis == 2) * AxisRotation(1, r[1], axis == 1) *
         AxisRotation(0, r[0], axis == 0);
}

// The representative of angle `a` (mod 2 pi) nearest to `ref`.
double WrapNear(double a, double ref) { return ref + math::WrapAngle(a - ref); }

// Clamps the free axes into their limits and holds fixed axes (periodic axes stay as they are;
// they are wrapped at the end).
Eigen::Vector3d Project(const PartAxes& ax, Eigen::Vector3d r) {
  for (int k = 0; k < 3; ++k) {
    if (!ax.free[k])
      r[k] = ax.fixed[k];
    else if (!ax.periodic[k])
      r[k] = std::clamp(r[k], ax.lo[k], ax.hi[k]);
  }
  return r;
}

// Projected Levenberg-Marquardt on the free axes of r': minimises ||R(r' + r~) - q||_F^2, the
// chordal distance between the refitted part orientation and the smoothed one (P', P'' and the
// parent frame are orthogonal, so this equals the distance of the world frames).
Eigen::Vector3d RefitFreeAxes(const PartAxes& ax, const Eigen::Matrix3d& q, Eigen::Vector3d r) {
  int free_idx[3], k = 0;
  for (int i = 0; i < 3; ++i)
    if (ax.free[i]) free_idx[k++] = i;
  auto cost_of = [&](const Eigen::Vector3d& x) {
    return (math::EulerTnbToMatrix(x + ax.base) - q).squaredNorm();
  };
  double cost = cost_of(r);
  double lambda = 1e-6;
  for (int iter = 0; iter < 100 && cost > 1e-30; ++iter) {
    const Eigen::Vector3d total = r + ax.base;
    const Eigen::Matrix3d res = math::EulerTnbToMatrix(total) - q;
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    std::array<Eigen::Matrix3d, 3> jac;
    for (int a = 0; a < k; ++a) jac[a] = EulerDerivative(total, free_idx[a]);
    for (int a = 0; a < k; ++a) {
      g[a] = (jac[a].array() * res.array()).sum();
      for (int b = 0; b < k; ++b) h(a, b) = (jac[a].array() * jac[b].array()).sum();
    }
    if (g.head(k).norm() < 1e-16) break;
    bool accepted = false;
    double step = 0.0;
    while (!accepted && lambda < 1e10) {
      const Eigen::MatrixXd lhs = h.topLeftCorner(k, k) + lambda * Eigen::MatrixXd::Identity(k, k);
      const Eigen::VectorXd delta = lhs.ldlt().solve(-g.head(k));
      Eigen::Vector3d candidate = r;
      for (int a = 0; a < k; ++a) candidate[free_idx[a]] += delta[a];
      candidate = Project(ax, candidate);
      const double c = cost_of(candidate);
      if (c < cost) {
        step = (candidate - r).norm();
        r = candidate;
        cost = c;
        lambda = std::max(lambda * 0.1, 1e-12);
        accepted = true;
      } else {
        lambda *= 10.0;
      }
    }
    if (!accepted || step < 1e-15) break;
  }
  return r;
}

// r'_bp from the rotation part of Q (Eq. 3.36-3.43), restricted to the part's degrees of
// freedom and limits. `reference` (the frame's input angles) picks among the equivalent Euler
// solutions: the two branches of Eq. 3.37-3.39, multiples of 2 pi, and the split of rt/rb at
// gimbal lock, where Eq. 3.40 alone (rb = 0) would not reproduce a pose with rb != 0.
Eigen::Vector3d FitPartAngles(const PartAxes& ax, const Eigen::Matrix3d& q,
                              const Eigen::Vector3d& reference, bool refit) {
  if (ax.AllFixed()) return ax.fixed;
  const Eigen::Vector3d ref_total = reference + ax.base;
  Eigen::Vector3d e = math::MatrixToEulerTnb(q, kGimbalTolerance);  // Eq. 3.37-3.42
  std::array<Eigen::Vector3d, 2> candidates;
  int num_candidates = 1;
  if (std::abs(q(2, 0)) >= 1.0 - kGimbalTolerance) {
    // Only rt - rb (rn = +pi/2) or rt + rb (rn = -pi/2) is determined; keep the reference rb.
    const double sign = q(2, 0) < 0 ? 1.0 : -1.0;
    e[0] += sign * ref_total[2];
    e[2] = ref_total[2];
    candidates[0] = e;
  } else {
    candidates[0] = e;
    candidates[1] = {e[0] + kPi, kPi - e[1], e[2] + kPi};  // the other solution of Eq. 3.36
    num_candidates = 2;
  }
  Eigen::Vector3d best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int c = 0; c < num_candidates; ++c) {
    Eigen::Vector3d r = candidates[c] - ax.base;  // Eq. 3.43
    for (int i = 0; i < 3; ++i) r[i] = WrapNear(r[i], reference[i]);
    const double cost = (r - reference).squaredNorm();
    if (cost < best_cost) {
      best_cost = cost;
      best = r;
    }
  }
  Eigen::Vector3d r = Project(ax, best);
  if (refit && (math::EulerTnbToMatrix(r + ax.base) - q).norm() > kExactResidual)
    r = RefitFreeAxes(ax, q, r);
  for (int i = 0; i < 3; ++i)
    if (ax.periodic[i]) r[i] = math::WrapAngle(r[i]);
  return r;
}

std::vector<PoseAngles> Smooth(const BodyModel& model, const std::vector<PoseAngles>& poses,
                               const SmoothingOptions& options, const ModelAxes& axes) {
  if (options.window < 1 || options.window % 2 == 0)
    throw InputError(
        "smoothing window", "",
        "expected an odd number of frames >= 1, got " + std::to_string(options.window));
  if (!(options.sigma_frames > 0.0))
    throw InputError(
        "smoothing sigma", "",
        "expected a positive number of frames, got " + std::to_string(options.sigma_frames));
  const int n = static_cast<int>(poses.size());
  const int half = options.window / 2;
  std::vector<double> kernel(half + 1);  // Gaussian bell over |j - t| (3.4)
  for (int k = 0; k <= half; ++k)
    kernel[k] = std::exp(-0.5 * k * k / (options.sigma_frames * options.sigma_frames));

  // Part frames of every input pose, computed once (Eq. 3.1/3.2).
  std::vector<std::array<Eigen::Isometry3d, kNumParts>> frames(n);
  for (int t = 0; t < n; ++t) frames[t] = ComputePartFrames(model, poses[t]);

  const Permutations& perm = Perm();
  std::vector<PoseAngles> out(n);
  for (int t = 0; t < n; ++t) {
    const int first = std::max(0, t - half), last = std::min(n - 1, t + half);
    double weight_sum = 0.0;
    for (int j = first; j <= last; ++j) weight_sum += kernel[std::abs(j - t)];

    PoseAngles& result = out[t];
    std::array<Eigen::Isometry3d, kNumParts> hat;  // the refitted frames H^_bp
    for (int part = 0; part < kNumParts; ++part) {
      // Mean PCS (Eq. 3.29-3.31): weighted mean origin and axes. The mean axes are made a
      // rotation by the nearest rotation (polar factor), which is the weighted chordal mean
      // argmin_R sum_j w_j ||R - R_j||_F^2 and treats the three axes alike.
      Eigen::Vector3d mean_t = Eigen::Vector3d::Zero();
      Eigen::Matrix3d mean_axes = Eigen::Matrix3d::Zero();
      for (int j = first; j <= last; ++j) {
        const double w = kernel[std::abs(j - t)] / weight_sum;
        mean_t += w * frames[j][part].translation();
        mean_axes += w * frames[j][part].linear();
      }
      const Eigen::Matrix3d mean_r = math::NearestRotation(mean_axes);

      // Recursive refit (Eq. 3.32-3.35): pre = H^_parent * T_bp * P'_bp; the rotation part of
      // Q = pre^-1 * H-_bp * P''^-1; its translation is dropped.
      Eigen::Isometry3d pre = Eigen::Isometry3d::Identity();
      if (part == kBEC) {
        pre.translation() = mean_t;  // Eq. 3.32
        result.root_translation = mean_t;
      } else {
        pre = hat[Part(part).parent];
        pre.translation() += pre.linear() * model.offset(part);
      }
      pre.linear() = pre.linear() * perm.p1[part];
      const Eigen::Matrix3d q = pre.linear().transpose() * mean_r * perm.p2[part].transpose();
      const Eigen::Vector3d r = FitPartAngles(axes[part], q, poses[t].rotation[part],
                                              options.refit_free_axes);  // Eq. 3.36-3.43
      result.rotation[part] = r;
      hat[part] = pre;  // Eq. 3.33
      hat[part].linear() =
          pre.linear() * math::EulerTnbToMatrix(r + axes[part].base) * perm.p2[part];
    }
  }
  return out;
}

}  // namespace

std::vector<PoseAngles> SmoothPoses(const BodyModel& model, const std::vector<PoseAngles>& poses,
                                    const SmoothingOptions& options) {
  return Smooth(model, poses, options, SkeletonAxes());
}

std::vector<Eigen::VectorXd> SmoothPoseVectors(const BodyModel& model, const ParameterSet& set,
                                               const std::vector<Eigen::VectorXd>& vectors,
                                               const SmoothingOptions& options) {
  std::vector<PoseAngles> angles;
  angles.reserve(vectors.size());
  for (const Eigen::VectorXd& v : vectors) angles.push_back(set.ToAngles(v));
  // The refit uses the set's degrees of freedom, so that FromAngles loses nothing but the spine
  // coupling.
  const std::vector<PoseAngles> smoothed = Smooth(model, angles, options, SetAxes(set));
  std::vector<Eigen::VectorXd> out;
  out.reserve(smoothed.size());
  for (const PoseAngles& a : smoothed) {
    out.push_back(set.FromAngles(a));
    set.Clamp(out.back());
  }
  return out;
}

}  // namespace umbra::body
