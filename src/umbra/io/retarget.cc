#include "umbra/io/retarget.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "umbra/body/kinematics.h"
#include "umbra/math/rotation.h"
#include "umbra/util/error.h"

namespace umbra::io {
namespace {

using body::FindJointPoint;

// umbra joint point -> BVH joint names in the CMU MotionBuilder, ASF (16_01) and DAZ-style
// conversions and on the 100-joint CC_Base rig of Character Creator / iClone (whose twist,
// share, finger, toe and face bones are not used), compared case-insensitively. A BVH joint sits at
// the start of its bone.
struct NameRule {
  const char* umbra;
  std::vector<const char*> bvh;
  double weight;
};
const std::vector<NameRule>& NameRules() {
  static const std::vector<NameRule> rules = {
      {"OSL", {"LeftUpLeg", "lfemur", "lThigh", "CC_Base_L_Thigh"}, 1.0},
      {"USL", {"LeftLeg", "ltibia", "lShin", "CC_Base_L_Calf"}, 1.0},
      {"FUL", {"LeftFoot", "lfoot", "CC_Base_L_Foot"}, 1.0},
      {"FBL", {"LeftToeBase", "ltoes", "CC_Base_L_ToeBase"}, 0.5},
      {"OSR", {"RightUpLeg", "rfemur", "rThigh", "CC_Base_R_Thigh"}, 1.0},
      {"USR", {"RightLeg", "rtibia", "rShin", "CC_Base_R_Calf"}, 1.0},
      {"FUR", {"RightFoot", "rfoot", "CC_Base_R_Foot"}, 1.0},
      {"FBR", {"RightToeBase", "rtoes", "CC_Base_R_ToeBase"}, 0.5},
      {"OAL", {"LeftArm", "lhumerus", "lShldr", "CC_Base_L_Upperarm"}, 1.0},
      {"UAL", {"LeftForeArm", "lradius", "lForeArm", "CC_Base_L_Forearm"}, 1.0},
      {"HAL", {"LeftHand", "lwrist", "lHand", "CC_Base_L_Hand"}, 1.0},
      {"OAR", {"RightArm", "rhumerus", "rShldr", "CC_Base_R_Upperarm"}, 1.0},
      {"UAR", {"RightForeArm", "rradius", "rForeArm", "CC_Base_R_Forearm"}, 1.0},
      {"HAR", {"RightHand", "rwrist", "rHand", "CC_Base_R_Hand"}, 1.0},
      {"KO", {"Head", "head", "CC_Base_Head"}, 0.5},
  };
  return rules;
}

bool SameName(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

// Bone groups for fitting the inner lengths: the distance between two (averaged) umbra points
// against the same in the recording; the listed lengths l_i are scaled by the ratio.
struct LengthGroup {
  std::vector<const char*> from, to;
  std::vector<int> lengths;  // 1-based l indices
  bool limb;                 // used to fit the unit scale
};
const std::vector<LengthGroup>& LengthGroups() {
  static const std::vector<LengthGroup> groups = {
      {{"OSL"}, {"OSR"}, {3}, false},
      {{"OSL"}, {"USL"}, {20}, true},
      {{"OSR"}, {"USR"}, {25}, true},
      {{"USL"}, {"FUL"}, {21}, true},
      {{"USR"}, {"FUR"}, {26}, true},
      {{"FUL"}, {"FBL"}, {22, 23, 24}, false},
      {{"FUR"}, {"FBR"}, {27, 28, 29}, false},
      {{"OAL"}, {"UAL"}, {33}, true},
      {{"OAR"}, {"UAR"}, {40}, true},
      {{"UAL"}, {"HAL"}, {34, 35, 36}, true},
      {{"UAR"}, {"HAR"}, {41, 42, 43}, true},
      {{"OAL"}, {"OAR"}, {14, 30, 37}, false},
      {{"OSL", "OSR"}, {"OAL", "OAR"}, {1, 2, 6, 7, 8, 9, 11, 12, 31, 38}, false},
      {{"OAL", "OAR"}, {"KO"}, {10, 15, 16, 17, 18}, false},
  };
  return groups;
}

double MeanDistance(const std::vector<std::vector<Eigen::Vector3d>>& frames,
                    const std::vector<int>& from, const std::vector<int>& to) {
  double sum = 0;
  for (const auto& p : frames) {
    Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
    for (int i : from) a += p[i];
    for (int i : to) b += p[i];
    sum += (a / from.size() - b / to.size()).norm();
  }
  return sum / frames.size();
}

// Residuals of one frame: weighted joint position differences, plus the temporal prior. The
// parameter block holds the pose entries listed in `free` (all of them, or one limb chain for
// restarts); the rest come from `base`.
struct FrameCost {
  const body::BodyModel* model;
  const body::ParameterSet* set;
  const std::vector<JointCorrespondence>* pairs;
  std::vector<Eigen::Vector3d> targets;  // per pair, umbra world mm
  Eigen::VectorXd prior;
  double prior_weight;
  Eigen::VectorXd base;
  std::vector<int> free;

  bool operator()(double const* const* parameters, double* residuals) const {
    Eigen::VectorXd p = base;
    for (size_t i = 0; i < free.size(); ++i) p[free[i]] = parameters[0][i];
    const auto frames = body::ComputePartFrames(*model, set->ToAngles(p));
    int r = 0;
    for (size_t k = 0; k < pairs->size(); ++k) {
      const int point = (*pairs)[k].umbra_point;
      Eigen::Vector3d x;
      if (point < body::kNumParts) {
        x = frames[point].translation();
      } else {
        const int e = point - body::kNumParts;
        x = frames[body::EndPoints()[e].parent] * model->end_point_offset(e);
      }
      const double w = std::sqrt((*pairs)[k].weight);
      for (int a = 0; a < 3; ++a) residuals[r++] = w * (x[a] - targets[k][a]);
    }
    for (int i : free) {
      // The pelvis translation is fully observed: no prior on it.
      const bool translation = set->parameter(i).kind == body::Parameter::Kind::kTranslation;
      residuals[r++] = translation ? 0.0 : prior_weight * (p[i] - prior[i]);
    }
    return true;
  }
};

// The pelvis orientation from hip and shoulder positions: b = left, t = up, n = forward.
Eigen::Vector3d PelvisRotation(const Eigen::Vector3d& left_hip, const Eigen::Vector3d& right_hip,
                               const Eigen::Vector3d& shoulders_mid) {
  const Eigen::Vector3d left = (left_hip - right_hip).normalized();
  const Eigen::Vector3d mid = 0.5 * (left_hip + right_hip);
  Eigen::Vector3d up = shoulders_mid - mid;
  up = (up - up.dot(left) * left).normalized();
  const Eigen::Vector3d forward = left.cross(up);
  Eigen::Matrix3d frame;
  frame << up, forward, left;  // columns t, n, b
  return math::MatrixToEulerTnb(body::PelvisBaseOrientation().transpose() * frame);
}

}  // namespace

namespace {
double LargestStep(const BvhMotion& bvh, int f) {
  const auto a = BvhWorldPositions(bvh, f), b = BvhWorldPositions(bvh, f + 1);
  double worst = 0;
  for (size_t j = 0; j < a.size(); ++j) worst = std::max(worst, (a[j] - b[j]).norm());
  return worst;
}
}  // namespace

int LeadingRestPoseFrames(const BvhMotion& bvh) {
  const int n = bvh.FrameCount();
  if (n < 40) return 0;
  // Size of the skeleton and its usual frame-to-frame motion, well after the start.
  const auto p = BvhWorldPositions(bvh, n / 2);
  Eigen::Vector3d lo = p[0], hi = p[0];
  for (const auto& q : p) {
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  const double extent = (hi - lo).norm();
  std::vector<double> steps;
  for (int f = 20; f < 30; ++f) steps.push_back(LargestStep(bvh, f));
  std::sort(steps.begin(), steps.end());
  const double typical = steps[steps.size() / 2];
  // The CMU conversions start with a T-pose and blend into the motion over a few frames: steps
  // of several percent of the body per frame, ten times the motion that follows. No person
  // moves like that; at most 24 frames are dropped.
  int drop = 0;
  while (drop < 24 && LargestStep(bvh, drop) > std::max(10.0 * typical, 0.01 * extent)) ++drop;
  return drop == 0 ? 0 : drop + 1;  // the last jumping frame's successor starts the motion
}

bool HasLeadingRestPose(const BvhMotion& bvh) { return LeadingRestPoseFrames(bvh) > 0; }

BvhMotion DropFirstFrames(const BvhMotion& bvh, int count) {
  BvhMotion out = bvh;
  out.frames = bvh.frames.bottomRows(bvh.FrameCount() - count);
  return out;
}

double RetargetResult::MeanResidual() const {
  if (mean_residual_mm.empty()) return 0;
  double s = 0;
  for (double r : mean_residual_mm) s += r;
  return s / mean_residual_mm.size();
}

Eigen::Matrix3d BvhToUmbraWorld() {
  Eigen::Matrix3d m;
  m << 0, 0, 1,  // forward = bvh z
      1, 0, 0,   // left = bvh x
      0, 1, 0;   // up = bvh y
  return m;
}

std::vector<JointCorrespondence> MatchJoints(const BvhMotion& bvh, const std::string& source) {
  std::vector<JointCorrespondence> pairs;
  std::string missing;
  for (const NameRule& rule : NameRules()) {
    int found = -1;
    for (size_t j = 0; j < bvh.joints.size() && found < 0; ++j)
      for (const char* name : rule.bvh)
        if (!bvh.joints[j].is_end_site && SameName(bvh.joints[j].name, name)) found = j;
    if (found >= 0) {
      pairs.push_back({FindJointPoint(rule.umbra), found, rule.weight});
    } else if (rule.weight >= 1.0) {
      missing += std::string(missing.empty() ? "" : ", ") + rule.umbra + " (" + rule.bvh[0] + ")";
    }
  }
  if (!missing.empty())
    throw InputError(source, "HIERARCHY",
                     "cannot find the BVH joints for " + missing +
                         "; expected CMU MotionBuilder, ASF, DAZ-style or CC_Base joint names");
  return pairs;
}

RetargetResult Retarget(const BvhMotion& source_motion, const std::string& source,
                        const RetargetOptions& options) {
  UMBRA_CHECK(options.set != nullptr, "no parameter set");
  const int rest_frames = options.drop_rest_pose ? LeadingRestPoseFrames(source_motion) : 0;
  const BvhMotion trimmed =
      rest_frames > 0 ? DropFirstFrames(source_motion, rest_frames) : source_motion;
  const BvhMotion bvh = options.fps > 0 && std::abs(options.fps - trimmed.fps()) > 1e-9
                            ? Resample(trimmed, options.fps)
                            : trimmed;
  const int total = bvh.FrameCount();
  const int start = options.start;
  const int count = options.count < 0 ? total - start : options.count;
  if (start < 0 || start >= total)
    throw InputError("--start", "",
                     "frame " + std::to_string(start) + " is outside the motion's " +
                         std::to_string(total) + " frames");
  if (count <= 0 || start + count > total)
    throw InputError("--frames", "",
                     std::to_string(count) + " frames from " + std::to_string(start) +
                         " exceed the motion's " + std::to_string(total) + " frames");

  RetargetResult result;
  result.correspondences = MatchJoints(bvh, source);
  const auto& pairs = result.correspondences;
  const Eigen::Matrix3d to_umbra = BvhToUmbraWorld();

  // Joint positions of the used frames, in umbra's axes but still in file units.
  std::vector<std::vector<Eigen::Vector3d>> raw(count);
  for (int f = 0; f < count; ++f) {
    const auto world = BvhWorldPositions(bvh, start + f);
    raw[f].assign(body::kNumJointPoints, Eigen::Vector3d::Zero());
    for (const auto& c : pairs) raw[f][c.umbra_point] = to_umbra * world[c.bvh_joint];
  }
  std::vector<bool> have(body::kNumJointPoints, false);
  for (const auto& c : pairs) have[c.umbra_point] = true;
  auto indices = [&](const std::vector<const char*>& names, bool& ok) {
    std::vector<int> idx;
    for (const char* n : names) {
      idx.push_back(FindJointPoint(n));
      ok = ok && have[idx.back()];
    }
    return idx;
  };

  // Every bone the lengths are measured from must have a finite, non-zero length in the file:
  // a zero one would scale l_i to 0 (and the unit fit to a division by zero), a huge one
  // overflows. Relative to the longest, so the file's unit does not matter.
  {
    auto bvh_names = [&](const std::vector<const char*>& umbra_names) {
      std::string text;
      for (const char* n : umbra_names)
        for (const auto& c : pairs)
          if (c.umbra_point == FindJointPoint(n))
            text += (text.empty() ? "" : "/") + bvh.joints[c.bvh_joint].name;
      return text;
    };
    double longest = 0;
    std::vector<double> distances;
    for (const LengthGroup& g : LengthGroups()) {
      bool ok = true;
      const auto from = indices(g.from, ok), to = indices(g.to, ok);
      distances.push_back(ok ? MeanDistance(raw, from, to) : -1);
      if (ok && !std::isfinite(distances.back()))
        throw InputError(source, "joint " + bvh_names(g.to),
                         "the bone from " + bvh_names(g.from) +
                             " is too long to compute (OFFSET or channel values out of range)");
      longest = std::max(longest, distances.back());
    }
    for (size_t i = 0; i < distances.size(); ++i) {
      const LengthGroup& g = LengthGroups()[i];
      if (distances[i] >= 0 && !(distances[i] > 1e-6 * longest))
        throw InputError(source, "joint " + bvh_names(g.to),
                         "the bone from " + bvh_names(g.from) +
                             " has length 0; expected non-zero OFFSETs along the skeleton");
    }
  }

  // Lengths, once (3.1.2): scale l_i by recorded / model bone length, a few rounds because
  // groups such as the trunk depend on several lengths.
  body::Shape shape = body::Shape::MeanMale();
  double unit = options.unit_mm;
  if (unit <= 0) {
    double model_sum = 0, file_sum = 0;
    body::BodyModel mean_model(shape);
    body::PoseState null_state(mean_model);
    null_state.Update(body::PoseAngles());
    const auto null_points = null_state.JointPoints();
    std::vector<std::vector<Eigen::Vector3d>> null_frames = {
        std::vector<Eigen::Vector3d>(null_points.begin(), null_points.end())};
    for (const LengthGroup& g : LengthGroups()) {
      bool ok = g.limb;
      const auto from = indices(g.from, ok), to = indices(g.to, ok);
      if (!ok) continue;
      model_sum += MeanDistance(null_frames, from, to);
      file_sum += MeanDistance(raw, from, to);
    }
    if (!(file_sum > 0))
      throw InputError(source, "HIERARCHY", "the limbs have length 0; cannot fit the unit");
    unit = model_sum / file_sum;
  }
  // A unit that makes the skeleton absurd (1e300 mm per unit, or 1e-300) would give NaN poses.
  {
    double longest = 0;
    for (const auto& frame : raw)
      for (const auto& p : frame) longest = std::max(longest, p.norm());
    char reach[32];
    std::snprintf(reach, sizeof reach, "%g", longest * unit);
    if (!std::isfinite(longest * unit) || longest * unit > 1e9 || longest * unit < 1)
      throw InputError(options.unit_mm > 0 ? "--unit-mm" : source, "",
                       "the skeleton would reach " + std::string(reach) +
                           " mm from the origin; expected 1 to 1e9 mm (check the unit)");
  }
  result.unit_mm = unit;
  for (auto& frame : raw)
    for (auto& p : frame) p *= unit;
  for (int round = 0; round < 4; ++round) {
    body::BodyModel model(shape);
    body::PoseState null_state(model);
    null_state.Update(body::PoseAngles());
    const auto null_points = null_state.JointPoints();
    std::vector<std::vector<Eigen::Vector3d>> null_frames = {
        std::vector<Eigen::Vector3d>(null_points.begin(), null_points.end())};
    for (const LengthGroup& g : LengthGroups()) {
      bool ok = true;
      const auto from = indices(g.from, ok), to = indices(g.to, ok);
      if (!ok) continue;
      const double ratio = MeanDistance(raw, from, to) / MeanDistance(null_frames, from, to);
      for (int l : g.lengths) shape.lengths[l - 1] *= ratio;
    }
  }
  const body::BodyModel model(shape);

  // Poses, frame by frame (warm start from the previous frame).
  const body::ParameterSet& set = *options.set;
  Eigen::VectorXd pose = set.NullPose();
  {
    const auto& p0 = raw[0];
    const int osl = FindJointPoint("OSL"), osr = FindJointPoint("OSR");
    const Eigen::Vector3d shoulders = 0.5 * (p0[FindJointPoint("OAL")] + p0[FindJointPoint("OAR")]);
    const Eigen::Vector3d r = PelvisRotation(p0[osl], p0[osr], shoulders);
    const Eigen::Vector3d mid = 0.5 * (p0[osl] + p0[osr]);
    for (int a = 0; a < 3; ++a) {
      pose[set.Find(std::string("BEC.") + "xyz"[a])] = mid[a];
      pose[set.Find(std::string("BEC.r") + "tnb"[a])] = r[a];
    }
  }
  result.motion.set = &set;
  result.motion.fps = bvh.fps();
  result.source_start_s = rest_frames / source_motion.fps() + start / bvh.fps();
  result.motion.first_frame = start;
  result.motion.shape = shape;
  result.targets.names.clear();
  for (const auto& c : pairs)
    result.targets.names.emplace_back(body::JointPointName(c.umbra_point));

  body::PoseState state(model);
  // Limb chains whose parameters get extra starting points when the warm start lands in a local
  // minimum (Euler angles near gimbal lock make the shoulders and hips prone to it).
  const std::vector<std::vector<int>> chains = {{body::kOAL, body::kUAL},
                                                {body::kOAR, body::kUAR},
                                                {body::kOSL, body::kUSL},
                                                {body::kOSR, body::kUSR}};
  // A limb this far off its targets after the warm start is in the wrong basin, not merely
  // limited by differing skeletons (those leave < 15 mm on the CMU clips).
  constexpr double kRestartErrorMm = 25.0;
  for (int f = 0; f < count; ++f) {
    std::vector<Eigen::Vector3d> targets;
    for (const auto& c : pairs) targets.push_back(raw[f][c.umbra_point]);
    const Eigen::VectorXd prior = pose;
    // Solves with all parameters, or only those of `free_parts`, starting from `x`; returns the
    // final cost.
    auto solve = [&](Eigen::VectorXd& x, const std::vector<int>& free_parts, int iterations) {
      std::vector<int> free;
      for (int i = 0; i < set.size(); ++i) {
        // A parameter without velocity (Table 3.4 gives the shoulder blades' t axis none) keeps
        // its starting value (the null pose; the pelvis's from the hips): the motion model
        // never moves it, so a truth that did would be out of reach of every tracker (the
        // clavicle twist of CMU clips spans 40 degrees, some 20 mm at the shoulder joint).
        if (set.parameter(i).vmax == 0) continue;
        if (free_parts.empty() || std::find(free_parts.begin(), free_parts.end(),
                                            set.parameter(i).part) != free_parts.end())
          free.push_back(i);
      }
      auto* cost = new FrameCost{
          &model, &set, &pairs, targets, prior, options.temporal_prior_mm_per_rad, x, free};
      auto* function = new ceres::DynamicNumericDiffCostFunction<FrameCost, ceres::CENTRAL>(cost);
      const int n = static_cast<int>(free.size());
      function->AddParameterBlock(n);
      function->SetNumResiduals(3 * static_cast<int>(pairs.size()) + n);
      std::vector<double> values(n);
      for (int i = 0; i < n; ++i) values[i] = x[free[i]];
      ceres::Problem problem;
      problem.AddResidualBlock(function, nullptr, values.data());
      for (int i = 0; i < n; ++i) {
        const body::Parameter& p = set.parameter(free[i]);
        const bool unbounded = p.kind == body::Parameter::Kind::kTranslation ||
                               (p.kind == body::Parameter::Kind::kRotation && p.part == body::kBEC);
        if (unbounded) continue;
        values[i] = std::clamp(values[i], p.min, p.max);
        problem.SetParameterLowerBound(values.data(), i, p.min);
        problem.SetParameterUpperBound(values.data(), i, p.max);
      }
      ceres::Solver::Options solver;
      solver.linear_solver_type = ceres::DENSE_QR;
      solver.max_num_iterations = iterations;
      solver.logging_type = ceres::SILENT;
      ceres::Solver::Summary summary;
      ceres::Solve(solver, &problem, &summary);
      for (int i = 0; i < n; ++i) x[free[i]] = values[i];
      return summary.final_cost;
    };
    auto chain_error = [&](const Eigen::VectorXd& x, const std::vector<int>& chain) {
      const auto frames = body::ComputePartFrames(model, set.ToAngles(x));
      double worst = 0;
      for (size_t k = 0; k < pairs.size(); ++k) {
        const int point = pairs[k].umbra_point;
        if (point >= body::kNumParts) continue;
        for (int part : chain)
          if (body::IsDescendantOrSelf(point, part) && point != chain.front())
            worst = std::max(worst, (frames[point].translation() - targets[k]).norm());
      }
      return worst;
    };
    double best_cost = solve(pose, {}, options.max_iterations);
    bool restarted = false;
    for (const auto& chain : chains) {
      if (chain_error(pose, chain) < kRestartErrorMm) continue;
      // Restart the chain's first joint from a grid of orientations, keep the best.
      const int first = set.Find(std::string(body::Part(chain.front()).name) + ".rt");
      if (first < 0) continue;
      Eigen::VectorXd best = pose;
      double best_chain = chain_error(pose, chain);
      for (double rt : {-1.0, 0.0, 1.0})
        for (double rn : {-1.2, -0.6, 0.0, 0.6, 1.2})
          for (double rb : {-0.8, 0.0, 0.8, 1.6}) {
            Eigen::VectorXd x = pose;
            x[first] = rt;
            x[first + 1] = rn;
            x[first + 2] = rb;
            solve(x, chain, 30);
            const double e = chain_error(x, chain);
            if (e < best_chain) {
              best_chain = e;
              best = x;
            }
          }
      pose = best;
      restarted = true;
    }
    if (restarted) best_cost = solve(pose, {}, options.max_iterations);
    (void)best_cost;
    const FrameCost* cost = nullptr;
    FrameCost residual_cost{&model, &set, &pairs, targets, prior, 0.0, pose, {}};
    cost = &residual_cost;
    set.Clamp(pose);
    result.motion.poses.push_back(pose);

    state.Update(set.ToAngles(pose));
    const auto points = state.JointPoints();
    double sum = 0, worst = 0;
    Eigen::Matrix3Xd target(3, pairs.size());
    for (size_t k = 0; k < pairs.size(); ++k) {
      const double d = (points[pairs[k].umbra_point] - cost->targets[k]).norm();
      sum += d;
      worst = std::max(worst, d);
      target.col(k) = cost->targets[k];
    }
    result.mean_residual_mm.push_back(sum / pairs.size());
    result.max_residual_mm.push_back(worst);
    result.targets.AddFrame(start + f, (start + f) / bvh.fps(), target);
    if (options.progress) options.progress(f + 1, count);
  }
  return result;
}

BvhMotion MotionToBvh(const Motion& motion) {
  const body::BodyModel model(motion.shape);
  BvhMotion bvh;
  bvh.frame_time = 1.0 / motion.fps;
  const Eigen::Matrix3d to_bvh = BvhToUmbraWorld().transpose();
  const std::vector<BvhChannel> rotations = {BvhChannel::kZrotation, BvhChannel::kYrotation,
                                             BvhChannel::kXrotation};
  for (int part = 0; part < body::kNumParts; ++part) {
    BvhJoint j;
    j.name = std::string(body::Part(part).name);
    j.parent = body::Part(part).parent;
    if (part == body::kBEC) {
      j.channels = {BvhChannel::kXposition, BvhChannel::kYposition, BvhChannel::kZposition};
    } else {
      j.offset = model.offset(part);
    }
    j.channels.insert(j.channels.end(), rotations.begin(), rotations.end());
    bvh.joints.push_back(j);
  }
  // Leaves get their end point as end site.
  const std::pair<int, int> ends[] = {{body::kSEH, body::kSEH0},
                                      {body::kFBL, body::kFBL0},
                                      {body::kFBR, body::kFBR0},
                                      {body::kFIL, body::kFIL0},
                                      {body::kFIR, body::kFIR0}};
  for (auto [part, point] : ends) {
    BvhJoint j;
    j.name = std::string(body::Part(part).name) + "End";
    j.parent = part;
    j.offset = model.end_point_offset(point);
    j.is_end_site = true;
    bvh.joints.push_back(j);
  }
  bvh.frames.resize(motion.num_frames(), 3 + 3 * body::kNumParts);
  body::PoseState state(model);
  for (int f = 0; f < motion.num_frames(); ++f) {
    state.Update(motion.set->ToAngles(motion.poses[f]));
    int c = 0;
    for (int part = 0; part < body::kNumParts; ++part) {
      Eigen::Matrix3d local;
      if (part == body::kBEC) {
        const Eigen::Vector3d t = to_bvh * state.frame(part).translation();
        for (int a = 0; a < 3; ++a) bvh.frames(f, c++) = t[a];
        local = to_bvh * state.frame(part).linear();
      } else {
        local =
            state.frame(body::Part(part).parent).linear().transpose() * state.frame(part).linear();
      }
      // BVH's "Zrotation Yrotation Xrotation" composes as Rz * Ry * Rx, exactly Eq. 3.36.
      const Eigen::Vector3d r = math::MatrixToEulerTnb(local);
      bvh.frames(f, c++) = math::RadToDeg(r[2]);
      bvh.frames(f, c++) = math::RadToDeg(r[1]);
      bvh.frames(f, c++) = math::RadToDeg(r[0]);
    }
  }
  return bvh;
}

nlohmann::json ToJson(const RetargetResult& r) {
  double worst = 0;
  for (double m : r.max_residual_mm) worst = std::max(worst, m);
  return {{"frames", r.motion.num_frames()},
          {"fps", r.motion.fps},
          {"parameter_set", std::string(r.motion.set->name())},
          {"mean_residual_mm", r.MeanResidual()},
          {"max_residual_mm", worst},
          {"unit_mm", r.unit_mm},
          {"matched_joints", r.correspondences.size()}};
}

}  // namespace umbra::io
