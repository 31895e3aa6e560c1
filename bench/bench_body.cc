// Human model benchmarks: forward kinematics with world vertices, and the cached update after
// one forearm changes (3.3.3).
#include <benchmark/benchmark.h>

#include "umbra/body/kinematics.h"

namespace umbra::body {
namespace {

PoseAngles SomePose() {
  const ParameterSet& set = ParameterSet::Tracking();
  Eigen::VectorXd p = set.NullPose();
  for (int i = 6; i < set.size(); ++i) {
    const Parameter& q = set.parameter(i);
    p[i] = q.min + 0.4 * (q.max - q.min);
  }
  return set.ToAngles(p);
}

void BM_ForwardKinematicsAndVertices(benchmark::State& state) {
  const BodyModel model;
  PoseState pose(model);
  const PoseAngles angles = SomePose();
  for (auto _ : state) {
    pose.UpdateAll(angles);
    benchmark::DoNotOptimize(pose.WorldVertices().data());
  }
  state.counters["vertices"] = static_cast<double>(pose.WorldVertices().size());
}
BENCHMARK(BM_ForwardKinematicsAndVertices);

void BM_ForwardKinematicsOnly(benchmark::State& state) {
  const BodyModel model;
  const PoseAngles angles = SomePose();
  for (auto _ : state) benchmark::DoNotOptimize(ComputePartFrames(model, angles));
}
BENCHMARK(BM_ForwardKinematicsOnly);

// A partition step changes one forearm: only UAL, HAL, FIL and their vertices are redone.
void BM_CachedForearmUpdate(benchmark::State& state) {
  const BodyModel model;
  PoseState pose(model);
  PoseAngles angles = SomePose();
  pose.UpdateAll(angles);
  pose.WorldVertices();
  double rn = -0.5;
  for (auto _ : state) {
    rn = rn < -1.5 ? -0.5 : rn - 0.01;
    angles.rotation[kUAL][1] = rn;
    pose.Update(angles);
    benchmark::DoNotOptimize(pose.WorldVertices().data());
  }
}
BENCHMARK(BM_CachedForearmUpdate);

}  // namespace
}  // namespace umbra::body
