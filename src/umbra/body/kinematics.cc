#include "umbra/body/kinematics.h"

#include "umbra/math/rotation.h"

namespace umbra::body {
namespace {

// The rotation of Eq. 3.2 for one part, r = r' + r~ (Eq. 3.6), with rt scaled by tau.
Eigen::Matrix3d PartRotation(int part, const Eigen::Vector3d& r_prime, double tau = 1.0) {
  Eigen::Vector3d r = r_prime + math::DegToRad(1.0) * Part(part).base_deg;
  r[0] *= tau;
  return math::EulerTnbToMatrix(r);
}

const std::array<Eigen::Matrix3d, kNumParts>& P1() {
  static const auto m = [] {
    std::array<Eigen::Matrix3d, kNumParts> a;
    for (int i = 0; i < kNumParts; ++i) a[i] = PermutationMatrix(Part(i).p1);
    a[kBEC] = PelvisBaseOrientation();
    return a;
  }();
  return m;
}

const std::array<Eigen::Matrix3d, kNumParts>& P2() {
  static const auto m = [] {
    std::array<Eigen::Matrix3d, kNumParts> a;
    for (int i = 0; i < kNumParts; ++i) a[i] = PermutationMatrix(Part(i).p2);
    return a;
  }();
  return m;
}

// Children lists, for invalidating descendants.
const std::array<std::vector<int>, kNumParts>& Children() {
  static const auto c = [] {
    std::array<std::vector<int>, kNumParts> a;
    for (int i = 1; i < kNumParts; ++i) a[Part(i).parent].push_back(i);
    return a;
  }();
  return c;
}

}  // namespace

const Eigen::Matrix3d& PelvisBaseOrientation() {
  static const Eigen::Matrix3d m = [] {
    Eigen::Matrix3d w;
    w.col(0) = Eigen::Vector3d::UnitZ();  // t: up
    w.col(1) = Eigen::Vector3d::UnitX();  // n: forward
    w.col(2) = Eigen::Vector3d::UnitY();  // b: left
    return w;
  }();
  return m;
}

std::array<Eigen::Isometry3d, kNumParts> ComputePartFrames(const BodyModel& model,
                                                           const PoseAngles& angles) {
  std::array<Eigen::Isometry3d, kNumParts> h;
  for (int part = 0; part < kNumParts; ++part) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    if (part == kBEC) {
      t.translation() = angles.root_translation;  // Eq. 3.1
    } else {
      t = h[Part(part).parent];
      t.translation() += t.linear() * model.offset(part);
    }
    t.linear() = t.linear() * P1()[part] * PartRotation(part, angles.rotation[part]) * P2()[part];
    h[part] = t;  // Eq. 3.2
  }
  return h;
}

PoseState::PoseState(const BodyModel& model) : model_(&model) {
  world_vertices_.resize(model.surface().local_vertices.size());
}

void PoseState::ComputePart(int part) {
  Eigen::Isometry3d pre = Eigen::Isometry3d::Identity();
  if (part == kBEC) {
    pre.translation() = angles_.root_translation;
  } else {
    pre = frames_[Part(part).parent];
    pre.translation() += pre.linear() * model_->offset(part);
  }
  pre.linear() = pre.linear() * P1()[part];
  pre_rotation_[part] = pre;
  frames_[part] = pre;
  frames_[part].linear() = pre.linear() * PartRotation(part, angles_.rotation[part]) * P2()[part];
  ++part_version_[part];
  ++frames_computed_;
}

PartMask PoseState::Update(const PoseAngles& angles) {
  if (!valid_) {
    UpdateAll(angles);
    return PartMask().set();
  }
  PartMask dirty;
  if (angles.root_translation != angles_.root_translation ||
      angles.rotation[kBEC] != angles_.rotation[kBEC])
    dirty.set(kBEC);
  for (int part = 1; part < kNumParts; ++part)
    if (angles.rotation[part] != angles_.rotation[part]) dirty.set(part);
  if (dirty.none()) return dirty;
  angles_ = angles;
  // Parts are in topological order: a dirty parent marks its children before they are visited.
  for (int part = 0; part < kNumParts; ++part) {
    if (!dirty.test(part)) continue;
    ComputePart(part);
    for (int child : Children()[part]) dirty.set(child);
  }
  return dirty;
}

void PoseState::UpdateAll(const PoseAngles& angles) {
  angles_ = angles;
  for (int part = 0; part < kNumParts; ++part) ComputePart(part);
  valid_ = true;
}

Eigen::Isometry3d PoseState::TwistedFrame(int part, double tau) const {
  Eigen::Isometry3d h = pre_rotation_[part];
  h.linear() = h.linear() * PartRotation(part, angles_.rotation[part], tau) * P2()[part];
  return h;
}

Eigen::Vector3d PoseState::EndPoint(int point) const {
  return frames_[EndPoints()[point].parent] * model_->end_point_offset(point);
}

std::array<Eigen::Vector3d, kNumJointPoints> PoseState::JointPoints() const {
  std::array<Eigen::Vector3d, kNumJointPoints> points;
  for (int part = 0; part < kNumParts; ++part) points[part] = JointCentre(part);
  for (int e = 0; e < kNumEndPoints; ++e) points[kNumParts + e] = EndPoint(e);
  return points;
}

void PoseState::RefreshVertices(int part) {
  const SurfaceMesh& mesh = model_->surface();
  const SurfaceTemplate& layout = *mesh.layout;
  const int first = layout.part_first_vertex(part);
  const int count = layout.part_num_vertices(part);
  const bool torsion = Part(part).torsion;
  int current_slice = -1;
  Eigen::Matrix3f rot = frames_[part].linear().cast<float>();
  const Eigen::Vector3f origin = frames_[part].translation().cast<float>();
  for (int v = first; v < first + count; ++v) {
    if (torsion && mesh.vertex_slice[v] != current_slice) {
      // Eq. 3.16: each slice turns about t by tau_i * rt. Vertices of a slice are contiguous.
      current_slice = mesh.vertex_slice[v];
      rot = TwistedFrame(part, mesh.slice_tau[current_slice]).linear().cast<float>();
    }
    world_vertices_[v] = rot * mesh.local_vertices[v] + origin;
  }
  vertex_version_[part] = part_version_[part];
}

const std::vector<Eigen::Vector3f>& PoseState::WorldVertices() {
  for (int part = 0; part < kNumParts; ++part)
    if (vertex_version_[part] != part_version_[part]) RefreshVertices(part);
  return world_vertices_;
}

}  // namespace umbra::body
