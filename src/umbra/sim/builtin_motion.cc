#include "umbra/sim/builtin_motion.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include "umbra/body/kinematics.h"
#include "umbra/body/pose_builder.h"
#include "umbra/body/shape_space.h"
#include "umbra/math/rotation.h"
#include "umbra/util/error.h"

namespace umbra::sim {
namespace {

using body::ParameterSet;
using math::DegToRad;
using math::kPi;

const ParameterSet& Tracking() { return ParameterSet::Tracking(); }

int Param(const char* name) { return body::TrackingParam(name); }

using body::PoseBuilder;

struct Key {
  double time;  // seconds in [0, period)
  Eigen::VectorXd pose;
};

// Periodic Catmull-Rom (cubic Hermite with finite-difference tangents, non-uniform keys).
Eigen::VectorXd Interpolate(const std::vector<Key>& keys, double period, double t) {
  const int n = static_cast<int>(keys.size());
  t = std::fmod(t, period);
  if (t < 0) t += period;
  int i = 0;
  while (i + 1 < n && keys[i + 1].time <= t) ++i;
  auto wrap = [n](int j) { return ((j % n) + n) % n; };
  auto time = [&](int j) {
    const int cycles = (j >= 0) ? j / n : -((-j + n - 1) / n);
    return keys[wrap(j)].time + cycles * period;
  };
  auto pose = [&](int j) -> const Eigen::VectorXd& { return keys[wrap(j)].pose; };
  const double t0 = time(i), t1 = time(i + 1), h = t1 - t0;
  const Eigen::VectorXd m0 = (pose(i + 1) - pose(i - 1)) / (time(i + 1) - time(i - 1));
  const Eigen::VectorXd m1 = (pose(i + 2) - pose(i)) / (time(i + 2) - time(i));
  const double s = (t - t0) / h, s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * pose(i) + (s3 - 2 * s2 + s) * h * m0 +
         (-2 * s3 + 3 * s2) * pose(i + 1) + (s3 - s2) * h * m1;
}

// One gait cycle (left heel strike at phase 0) as 8 key poses. Sagittal hip and knee angles
// follow the usual walking curves; arms swing against the legs, the pelvis and the upper spine
// counter-rotate. The scales shrink the gait to stepping on the spot.
std::vector<Key> GaitKeys(double cycle, double hip_scale, double knee_scale, double arm_deg) {
  static constexpr double kHip[8] = {20, 15, 5, -3, -10, -5, 12, 24};
  static constexpr double kKnee[8] = {3, 15, 8, 4, 8, 32, 52, 25};
  std::vector<Key> keys;
  for (int i = 0; i < 8; ++i) {
    const double c = std::cos(2 * kPi * i / 8.0);
    PoseBuilder b;
    b.Leg(true, kHip[i] * hip_scale, 2 + (kKnee[i] - 2) * knee_scale);
    b.Leg(false, kHip[(i + 4) % 8] * hip_scale, 2 + (kKnee[(i + 4) % 8] - 2) * knee_scale);
    b.Arm(true, -arm_deg * c, 25, 15 + 0.3 * arm_deg * (1 - c));
    b.Arm(false, arm_deg * c, 25, 15 + 0.3 * arm_deg * (1 + c));
    b.SetDeg("BEC.rt", -4 * c * hip_scale);
    b.Set("US.qt", 0.5 + 0.05 * c * hip_scale);
    keys.push_back({cycle * i / 8.0, b.pose()});
  }
  return keys;
}

// A motion: key poses (root translation and heading ignored; BEC.rt is added to the heading)
// and a pelvis path giving the floor position and heading at time t.
struct Definition {
  std::vector<Key> keys;
  double period = 1.0;
  double seconds = 1.0;      // natural length
  bool anchor_feet = false;  // keep the ankles' midpoint on the path position (standing motions)
  std::function<void(double, Eigen::Vector2d&, double&)> path;
};

constexpr double kGaitCycle = 1.15;  // s
constexpr double kCircleRadius = 1500.0;
constexpr double kTurnSeconds = 8.0;

// Walking speed that matches the stance foot's travel relative to the pelvis, so feet barely
// slide: the left ankle moves from its heel-strike position to its mid-stance-extension one in
// half a cycle.
double GaitSpeed(const body::BodyModel& model, const std::vector<Key>& keys) {
  body::PoseState state(model);
  state.UpdateAll(Tracking().ToAngles(keys[0].pose));
  const double x0 = state.JointCentre(body::kFUL).x();
  state.UpdateAll(Tracking().ToAngles(keys[4].pose));
  const double x1 = state.JointCentre(body::kFUL).x();
  return std::max(300.0, (x0 - x1) / (keys[4].time - keys[0].time));  // mm/s
}

Definition Define(std::string_view name, const body::BodyModel& model,
                  const BuiltinMotionOptions& options) {
  Definition d;
  if (name == "walk-circle" || name == "walk-line") {
    d.keys = GaitKeys(kGaitCycle, 1.0, 1.0, 14);
    d.period = kGaitCycle;
    const double v = GaitSpeed(model, d.keys);
    if (name == "walk-circle") {
      d.seconds = 2 * kPi * kCircleRadius / v;
      d.path = [v](double t, Eigen::Vector2d& xy, double& heading) {
        const double a = v * t / kCircleRadius;
        xy = {kCircleRadius * std::sin(a), -kCircleRadius * std::cos(a)};
        heading = a;
      };
    } else {
      const Eigen::Vector2d from = options.from, to = options.to;
      const Eigen::Vector2d dir =
          (to - from).norm() > 0 ? (to - from).normalized() : Eigen::Vector2d(1, 0);
      d.seconds = std::max(1.0, (to - from).norm() / v);
      d.path = [v, from, dir](double t, Eigen::Vector2d& xy, double& heading) {
        xy = from + dir * (v * t);
        heading = std::atan2(dir.y(), dir.x());
      };
    }
  } else if (name == "turn") {
    d.keys = GaitKeys(1.0, 0.35, 0.55, 4);
    d.period = 1.0;
    d.seconds = kTurnSeconds;
    d.path = [](double t, Eigen::Vector2d& xy, double& heading) {
      xy = Eigen::Vector2d::Zero();
      heading = 0.5 * kPi * (1 - std::cos(2 * kPi * t / kTurnSeconds));
    };
  } else if (name == "wave") {
    const Eigen::VectorXd neutral = PoseBuilder().pose();
    auto raised = [](double elbow) {
      PoseBuilder b;
      b.SetDeg("OAR.rn", -15).SetDeg("OAR.rb", 10).SetDeg("OAR.rt", 90).SetDeg("UAR.rn", -elbow);
      b.Set("HS.qt", 0.42);
      return b.pose();
    };
    d.keys = {{0.0, neutral},      {0.6, neutral},    {1.6, raised(90)},   {2.0, raised(65)},
              {2.35, raised(110)}, {2.7, raised(65)}, {3.05, raised(110)}, {3.4, raised(65)},
              {3.75, raised(110)}, {4.1, raised(90)}, {5.1, neutral}};
    d.period = d.seconds = 6.0;
    d.anchor_feet = true;
  } else if (name == "bend") {
    const Eigen::VectorXd neutral = PoseBuilder().pose();
    PoseBuilder b;
    b.SetDeg("BEC.rb", 30).Set("LS.qb", 0.68).Set("US.qb", 0.68).Set("HS.qb", 0.55);
    b.Leg(true, 38, 8).Leg(false, 38, 8).Arm(true, 62, 20, 15).Arm(false, 62, 20, 15);
    d.keys = {{0.0, neutral}, {0.7, neutral}, {2.2, b.pose()}, {3.0, b.pose()}, {4.4, neutral}};
    d.period = d.seconds = 5.0;
    d.anchor_feet = true;
  } else {
    std::string known;
    for (const std::string& n : BuiltinMotionNames()) known += (known.empty() ? "" : ", ") + n;
    throw InputError("--motion", "builtin:" + std::string(name),
                     "unknown builtin motion; known: " + known);
  }
  if (!d.path) {
    d.path = [](double, Eigen::Vector2d& xy, double& heading) {
      xy = Eigen::Vector2d::Zero();
      heading = 0;
    };
  }
  return d;
}

}  // namespace

std::vector<std::string> BuiltinMotionNames() {
  return {"walk-circle", "wave", "bend", "turn", "walk-line"};
}

bool IsBuiltinMotion(std::string_view name) {
  for (const std::string& n : BuiltinMotionNames())
    if (n == name) return true;
  return false;
}

double BuiltinMotionSeconds(std::string_view name) {
  const body::BodyModel model;
  return Define(name, model, {}).seconds;
}

io::Motion MakeBuiltinMotion(std::string_view name, const body::Shape& shape,
                             const BuiltinMotionOptions& options) {
  if (!(options.fps > 0) || !std::isfinite(options.fps))
    throw InputError("--fps", "", "expected a positive frame rate");
  const body::BodyModel model(shape);
  const Definition d = Define(name, model, options);
  const ParameterSet& set = Tracking();
  const int frames = options.frames >= 0
                         ? options.frames
                         : std::max(1, static_cast<int>(std::lround(d.seconds * options.fps)));
  io::Motion motion;
  motion.set = &set;
  motion.fps = options.fps;
  motion.first_frame = options.start;
  motion.shape = model.shape();
  const int ix = Param("BEC.x"), iy = Param("BEC.y"), iz = Param("BEC.z"), iyaw = Param("BEC.rt");
  body::PoseState state(model);
  for (int k = 0; k < frames; ++k) {
    const double t = (options.start + k) / options.fps;
    Eigen::VectorXd pose = Interpolate(d.keys, d.period, t);
    Eigen::Vector2d xy;
    double heading = 0;
    d.path(t, xy, heading);
    pose[iyaw] += heading;
    pose[ix] = xy.x();
    pose[iy] = xy.y();
    pose[iz] = 0;
    set.Clamp(pose);
    state.Update(set.ToAngles(pose));
    float lowest = std::numeric_limits<float>::infinity();
    for (const Eigen::Vector3f& v : state.WorldVertices()) lowest = std::min(lowest, v.z());
    if (!std::isfinite(lowest))  // no surface: the sole under the ball of the foot
      lowest = static_cast<float>(
          std::min(state.JointCentre(body::kFBL).z(), state.JointCentre(body::kFBR).z()) -
          body::kSoleThicknessMm);
    pose[iz] = -lowest;
    if (d.anchor_feet) {
      const Eigen::Vector3d mid =
          0.5 * (state.JointCentre(body::kFUL) + state.JointCentre(body::kFUR));
      pose[ix] += xy.x() - mid.x();
      pose[iy] += xy.y() - mid.y();
    }
    motion.poses.push_back(pose);
  }
  return motion;
}

}  // namespace umbra::sim
