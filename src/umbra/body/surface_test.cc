#include "umbra/body/surface.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

#include "umbra/body/kinematics.h"
#include "umbra/math/rotation.h"
#include "umbra/util/error.h"

namespace umbra::body {
namespace {

using math::DegToRad;
using math::kPi;

const SurfaceTemplate& Tpl() { return SurfaceTemplate::Get(); }

bool HasSurface(int part) { return part != kSEH; }

int SliceIndex(const std::string& name) {
  for (int i = 0; i < Tpl().num_slices(); ++i)
    if (Tpl().slices()[i].name == name) return i;
  return -1;
}

// The stacking axis of a slice: the axis along which its cap vertices stick out (t except for
// the thorax BRK).
int StackAxisOf(int part) { return part == kBRK ? 1 : 0; }

PoseAngles NullPose() {
  PoseAngles a;
  a.root_translation = {0, 0, 1000};
  return a;
}

std::vector<Eigen::Vector3f> World(const BodyModel& model, const PoseAngles& angles) {
  PoseState state(model);
  state.UpdateAll(angles);
  return state.WorldVertices();
}

// Signed volume of one part's closed mesh (divergence theorem), mm^3.
double SignedVolume(const std::vector<Eigen::Vector3f>& v, const SurfaceMesh& mesh, int part) {
  double vol = 0.0;
  const int first = Tpl().part_first_triangle(part);
  for (int i = first; i < first + Tpl().part_num_triangles(part); ++i) {
    const Eigen::Vector3i& t = mesh.triangles[i];
    vol += v[t[0]].cast<double>().dot(v[t[1]].cast<double>().cross(v[t[2]].cast<double>())) / 6;
  }
  return vol;
}

// Winding number of a part's closed mesh about p (1 inside, 0 outside).
double Winding(const std::vector<Eigen::Vector3f>& v, const SurfaceMesh& mesh, int part,
               const Eigen::Vector3d& p) {
  double omega = 0.0;
  const int first = Tpl().part_first_triangle(part);
  for (int i = first; i < first + Tpl().part_num_triangles(part); ++i) {
    const Eigen::Vector3i& t = mesh.triangles[i];
    const Eigen::Vector3d a = v[t[0]].cast<double>() - p, b = v[t[1]].cast<double>() - p,
                          c = v[t[2]].cast<double>() - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    omega += 2.0 * std::atan2(a.dot(b.cross(c)),
                              la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la);
  }
  return omega / (4.0 * kPi);
}

// Perimeter of a slice's ring (its vertices without the cap vertex).
double RingPerimeter(const SurfaceMesh& mesh, int slice) {
  std::vector<Eigen::Vector3f> ring;
  const int axis = StackAxisOf(Tpl().slices()[slice].part);
  for (int v = 0; v < Tpl().num_vertices(); ++v)
    if (mesh.vertex_slice[v] == slice && Tpl().relative_vertices()[v][axis] == 0.0)
      ring.push_back(mesh.local_vertices[v]);
  double p = 0.0;
  for (size_t k = 0; k < ring.size(); ++k) p += (ring[(k + 1) % ring.size()] - ring[k]).norm();
  return p;
}

TEST(SurfaceTemplate, CountsNearThesisResolution) {
  // The thesis: 962 vertices, 1908 triangles (3.1.2).
  EXPECT_GE(Tpl().num_vertices(), 800);
  EXPECT_LE(Tpl().num_vertices(), 1200);
  EXPECT_GE(Tpl().num_triangles(), 1600);
  EXPECT_LE(Tpl().num_triangles(), 2400);
  EXPECT_EQ(static_cast<int>(Tpl().vertex_slice().size()), Tpl().num_vertices());
  EXPECT_EQ(Tpl().MeanScales().size(), 6 * Tpl().num_slices());
  std::printf("surface: %d slices, %d vertices, %d triangles\n", Tpl().num_slices(),
              Tpl().num_vertices(), Tpl().num_triangles());
  for (int part = 0; part < kNumParts; ++part)
    EXPECT_EQ(Tpl().part_num_vertices(part) > 0, HasSurface(part)) << Part(part).name;
}

TEST(SurfaceTemplate, LayoutIsContiguousPerPartAndSlice) {
  int next_vertex = 0, next_triangle = 0;
  for (int part = 0; part < kNumParts; ++part) {
    EXPECT_EQ(Tpl().part_first_vertex(part), next_vertex) << Part(part).name;
    EXPECT_EQ(Tpl().part_first_triangle(part), next_triangle) << Part(part).name;
    next_vertex += Tpl().part_num_vertices(part);
    next_triangle += Tpl().part_num_triangles(part);
  }
  EXPECT_EQ(next_vertex, Tpl().num_vertices());
  EXPECT_EQ(next_triangle, Tpl().num_triangles());
  // Each vertex's slice belongs to the vertex's part; a slice's vertices are contiguous.
  std::vector<int> seen(Tpl().num_slices(), 0);
  for (int part = 0; part < kNumParts; ++part) {
    const int first = Tpl().part_first_vertex(part);
    for (int v = first; v < first + Tpl().part_num_vertices(part); ++v) {
      const int s = Tpl().vertex_slice()[v];
      EXPECT_EQ(Tpl().slices()[s].part, part);
      if (v == first || Tpl().vertex_slice()[v - 1] != s) {
        EXPECT_EQ(seen[s]++, 0) << s;
      }
    }
  }
  for (const auto& s : Tpl().slices()) {
    EXPECT_GE(s.tau, 0.0);
    EXPECT_LE(s.tau, 1.0);
    if (!Part(s.part).torsion) {
      EXPECT_EQ(s.tau, 0.0) << s.name;
    }
    EXPECT_TRUE((s.mean_scales.array() > 0).all()) << s.name;
  }
  for (const Eigen::Vector3d& r : Tpl().relative_vertices())
    EXPECT_LE(r.cwiseAbs().maxCoeff(), 1.0);
}

TEST(SurfaceTemplate, TrianglesUseOnlyTheirPartsVertices) {
  for (int part = 0; part < kNumParts; ++part) {
    const int v0 = Tpl().part_first_vertex(part), v1 = v0 + Tpl().part_num_vertices(part);
    const int first = Tpl().part_first_triangle(part);
    for (int i = first; i < first + Tpl().part_num_triangles(part); ++i)
      for (int k = 0; k < 3; ++k) {
        EXPECT_GE(Tpl().triangles()[i][k], v0) << Part(part).name;
        EXPECT_LT(Tpl().triangles()[i][k], v1) << Part(part).name;
      }
  }
}

TEST(SurfaceTemplate, EveryPartMeshIsClosedAndTwoManifold) {
  for (int part = 0; part < kNumParts; ++part) {
    if (!HasSurface(part)) continue;
    // Each directed edge once, and its reverse once: every edge in exactly two triangles with
    // consistent orientation.
    std::map<std::pair<int, int>, int> directed;
    const int first = Tpl().part_first_triangle(part);
    for (int i = first; i < first + Tpl().part_num_triangles(part); ++i) {
      const Eigen::Vector3i& t = Tpl().triangles()[i];
      ASSERT_TRUE(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
      for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
    }
    for (const auto& [edge, count] : directed) {
      EXPECT_EQ(count, 1) << Part(part).name;
      const auto reverse = directed.find({edge.second, edge.first});
      ASSERT_NE(reverse, directed.end()) << Part(part).name << ": open edge";
      EXPECT_EQ(reverse->second, 1);
    }
    // A closed genus-0 surface: V - E + F = 2, and every vertex is used.
    const int nv = Tpl().part_num_vertices(part), nf = Tpl().part_num_triangles(part);
    EXPECT_EQ(nv - static_cast<int>(directed.size()) / 2 + nf, 2) << Part(part).name;
  }
}

TEST(SurfaceMesh, OutwardOrientedWithoutDegenerateTriangles) {
  const BodyModel model;
  const SurfaceMesh& mesh = model.surface();
  for (int part = 0; part < kNumParts; ++part) {
    if (!HasSurface(part)) continue;
    EXPECT_GT(SignedVolume(mesh.local_vertices, mesh, part), 0.0) << Part(part).name;
  }
  double min_area = std::numeric_limits<double>::max();
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const auto& v = mesh.local_vertices;
    min_area =
        std::min<double>(min_area, 0.5 * (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]).norm());
  }
  EXPECT_GT(min_area, 1.0);  // mm^2
}

TEST(SurfaceMesh, VolumeOfMeanMale) {
  // 79 kg at about 1.0 kg/l is about 78 l; overlapping parts add to the plain sum.
  const BodyModel model;
  double sum = 0.0;
  for (int part = 0; part < kNumParts; ++part)
    if (HasSurface(part))
      sum += SignedVolume(model.surface().local_vertices, model.surface(), part);
  std::printf("summed part volume %.1f l\n", sum * 1e-6);
  EXPECT_GT(sum * 1e-6, 60.0);
  EXPECT_LT(sum * 1e-6, 110.0);
}

TEST(SurfaceMesh, NullPoseHeightAndSoles) {
  const BodyModel model;
  PoseState state(model);
  state.UpdateAll(NullPose());
  const std::vector<Eigen::Vector3f>& w = state.WorldVertices();
  const double skull = state.EndPoint(kKO0).z();  // 1803.5
  double top = -1e9, bottom = 1e9;
  int lowest = -1;
  for (int v = 0; v < static_cast<int>(w.size()); ++v) {
    top = std::max<double>(top, w[v].z());
    if (w[v].z() < bottom) bottom = w[v].z(), lowest = v;
  }
  EXPECT_NEAR(top, skull, 0.03 * (skull - bottom));
  EXPECT_GE(top, skull - 2.0);
  EXPECT_LE(top, skull + 10.0);
  // Ankle at z = 149, ball of foot at 77: the soles stand on a floor at KO0 - stature
  // (1803.5 - 1748 = 55), i.e. about 25 mm below the ball-of-foot joint.
  EXPECT_GT(bottom, 45.0);
  EXPECT_LT(bottom, 65.0);
  const int part = model.surface().slice_part[model.surface().vertex_slice[lowest]];
  EXPECT_TRUE(part == kFUL || part == kFUR || part == kFBL || part == kFBR) << Part(part).name;
  // Both soles and toes reach the floor.
  for (int foot : {kFUL, kFUR, kFBL, kFBR}) {
    double low = 1e9;
    const int first = Tpl().part_first_vertex(foot);
    for (int v = first; v < first + Tpl().part_num_vertices(foot); ++v)
      low = std::min<double>(low, w[v].z());
    EXPECT_NEAR(low, bottom, 5.0) << Part(foot).name;
  }
}

TEST(SurfaceMesh, NullPoseIsMirrorSymmetric) {
  const BodyModel model;
  const std::vector<Eigen::Vector3f> w = World(model, NullPose());
  double worst = 0.0;
  for (const Eigen::Vector3f& p : w) {
    const Eigen::Vector3f m(p.x(), -p.y(), p.z());
    double best = 1e9;
    for (const Eigen::Vector3f& q : w) best = std::min<double>(best, (q - m).norm());
    worst = std::max(worst, best);
  }
  EXPECT_LT(worst, 1.0);
}

TEST(SurfaceMesh, TorsionTwistsThighSlicesByTau) {
  // Eq. 3.16: slice i of a torsion part turns about t by tau_i * rt.
  const BodyModel model;
  const SurfaceMesh& mesh = model.surface();
  PoseState rest(model), twisted(model);
  rest.UpdateAll(NullPose());
  PoseAngles a = NullPose();
  a.rotation[kOSL][0] = DegToRad(40);
  twisted.UpdateAll(a);
  const std::vector<Eigen::Vector3f> w0 = rest.WorldVertices();
  const std::vector<Eigen::Vector3f> w1 = twisted.WorldVertices();
  const Eigen::Isometry3d h0_inv = rest.frame(kOSL).inverse();
  // Angle of a vertex about the rest thigh axis (t), between the two poses.
  const auto twist = [&](int v) {
    const Eigen::Vector3d p0 = h0_inv * w0[v].cast<double>(), p1 = h0_inv * w1[v].cast<double>();
    EXPECT_NEAR(p1.x(), p0.x(), 1e-3);  // stays on its slice plane
    EXPECT_NEAR(p1.tail<2>().norm(), p0.tail<2>().norm(), 1e-3);
    return std::atan2(p0.y() * p1.z() - p0.z() * p1.y(), p0.tail<2>().dot(p1.tail<2>()));
  };
  bool saw_tau0 = false, saw_tau1 = false;
  const int first = Tpl().part_first_vertex(kOSL);
  for (int v = first; v < first + Tpl().part_num_vertices(kOSL); ++v) {
    const double tau = mesh.slice_tau[mesh.vertex_slice[v]];
    saw_tau0 |= tau == 0.0;
    saw_tau1 |= tau == 1.0;
    if (mesh.local_vertices[v].tail<2>().norm() > 1.0) {
      EXPECT_NEAR(twist(v), DegToRad(40) * tau, 1e-5) << "tau " << tau;
    }
    const Eigen::Vector3d expected =
        twisted.TwistedFrame(kOSL, tau) * mesh.local_vertices[v].cast<double>();
    EXPECT_LT((w1[v].cast<double>() - expected).norm(), 1e-3);
  }
  EXPECT_TRUE(saw_tau0 && saw_tau1);
  // The shin (on the thigh's axis) turns rigidly by the full angle; the pelvis stays.
  for (int v = Tpl().part_first_vertex(kUSL); v < Tpl().part_first_vertex(kFUL); ++v) {
    if (mesh.local_vertices[v].tail<2>().norm() > 1.0) {
      EXPECT_NEAR(twist(v), DegToRad(40), 1e-5);
    }
  }
  for (int v = Tpl().part_first_vertex(kBEC); v < Tpl().part_first_vertex(kULW); ++v)
    EXPECT_LT((w1[v] - w0[v]).norm(), 1e-3);
}

TEST(SurfaceMesh, SliceScalesScaleDistanceFromSliceOrigin) {
  const Lengths lengths = MeanMaleLengths();
  const Eigen::VectorXd mean = Tpl().MeanScales();
  const SurfaceMesh base = SurfaceMesh::Build(lengths, Eigen::VectorXd());
  for (const char* name : {"OSL.2", "KO.0", "BRK.2", "FUR.3"}) {
    const int s = SliceIndex(name);
    ASSERT_GE(s, 0) << name;
    Eigen::VectorXd scales = mean;
    scales.segment<6>(6 * s) *= 2.0;
    const SurfaceMesh m = SurfaceMesh::Build(lengths, scales);
    Eigen::Vector3d origin;
    for (int axis = 0; axis < 3; ++axis)
      origin[axis] = Tpl().slices()[s].origin[axis].Evaluate(lengths);
    int moved = 0;
    for (int v = 0; v < Tpl().num_vertices(); ++v) {
      const Eigen::Vector3d p0 = base.local_vertices[v].cast<double>() - origin;
      const Eigen::Vector3d p1 = m.local_vertices[v].cast<double>() - origin;
      if (m.vertex_slice[v] == s) {
        EXPECT_LT((p1 - 2.0 * p0).norm(), 1e-3) << name;
        ++moved;
      } else {
        EXPECT_EQ(m.local_vertices[v], base.local_vertices[v]);
      }
    }
    EXPECT_GE(moved, 8);
  }
}

TEST(SurfaceMesh, SliceOriginsFollowInnerLengths) {
  // A longer thigh (l20) stretches the thigh's slices along t; the ring shapes stay.
  Lengths lengths = MeanMaleLengths();
  const SurfaceMesh base = SurfaceMesh::Build(lengths, Eigen::VectorXd());
  lengths[19] *= 1.2;
  const SurfaceMesh longer = SurfaceMesh::Build(lengths, Eigen::VectorXd());
  const int first = Tpl().part_first_vertex(kOSL);
  for (int v = first; v < first + Tpl().part_num_vertices(kOSL); ++v) {
    const double t0 = Tpl().slices()[base.vertex_slice[v]].origin[0].Evaluate(MeanMaleLengths());
    const Eigen::Vector3f d = longer.local_vertices[v] - base.local_vertices[v];
    EXPECT_NEAR(d.x(), 0.2 * t0, 1e-3);
    EXPECT_NEAR(d.tail<2>().norm(), 0.0, 1e-4);
  }
}

TEST(SurfaceMesh, BadScalesThrowInputError) {
  const Lengths lengths = MeanMaleLengths();
  const Eigen::VectorXd mean = Tpl().MeanScales();
  EXPECT_THROW(SurfaceMesh::Build(lengths, mean.head(mean.size() - 1)), InputError);
  for (double bad : {0.0, -5.0, std::numeric_limits<double>::quiet_NaN(),
                     std::numeric_limits<double>::infinity()}) {
    Eigen::VectorXd s = mean;
    s[13] = bad;
    try {
      SurfaceMesh::Build(lengths, s);
      ADD_FAILURE() << "no throw for " << bad;
    } catch (const InputError& e) {
      EXPECT_EQ(e.source(), "shape");
      EXPECT_EQ(e.where(), "slice_scales[13]");
      EXPECT_THAT(e.what(), ::testing::HasSubstr("expected"));
    }
  }
  Shape shape;
  shape.slice_scales = mean;
  shape.slice_scales[0] = -1.0;
  EXPECT_THROW(BodyModel{shape}, InputError);
}

TEST(SurfaceMesh, CircumferencesMatchAnsurMeans) {
  // ANSUR II means of men of 1720-1780 mm and 70-86 kg; the extreme ring of a part against the
  // measurement, within 10 %.
  const BodyModel model;
  const SurfaceMesh& mesh = model.surface();
  struct Target {
    int part;
    bool max;
    double mm;
    const char* what;
  };
  for (const Target& t : std::vector<Target>{{kOSL, true, 602, "thigh"},
                                             {kUSL, true, 381, "calf"},
                                             {kUSL, false, 224, "ankle"},
                                             {kOAL, true, 320, "upper arm"},
                                             {kUAL, true, 285, "forearm"},
                                             {kUAL, false, 173, "wrist"},
                                             {kHAL, true, 210, "hand"},
                                             {kFUL, false, 248, "ball of foot"},
                                             {kOHW, false, 388, "neck"},
                                             {kKO, true, 572, "head"},
                                             {kBEC, true, 986, "buttock"},
                                             {kOLW, false, 889, "waist"},
                                             {kUBW, true, 1019, "chest"}}) {
    double best = t.max ? 0.0 : 1e9;
    for (int s = 0; s < Tpl().num_slices(); ++s)
      if (Tpl().slices()[s].part == t.part)
        best =
            t.max ? std::max(best, RingPerimeter(mesh, s)) : std::min(best, RingPerimeter(mesh, s));
    EXPECT_NEAR(best, t.mm, 0.1 * t.mm) << t.what;
  }
}

// Sample points around a joint centre: 26 directions at `radius`.
std::vector<Eigen::Vector3d> Around(const Eigen::Vector3d& c, double radius) {
  std::vector<Eigen::Vector3d> p;
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z)
        if (x || y || z) p.push_back(c + radius * Eigen::Vector3d(x, y, z).normalized());
  return p;
}

TEST(SurfaceMesh, NoGapsAtBentJoints) {
  // Around every joint between two surfaced parts, a ball of 60 % of the child's smallest
  // radius at its first slice lies inside the parent's or the child's mesh, in a range of poses
  // (knees and elbows bent far, thighs lifted, spine and neck twisted, wrists and ankles bent).
  const BodyModel model;
  const SurfaceMesh& mesh = model.surface();
  std::vector<PoseAngles> poses(4, NullPose());
  poses[1].rotation[kUSL][1] = poses[1].rotation[kUSR][1] = DegToRad(60);
  poses[1].rotation[kUAL][1] = poses[1].rotation[kUAR][1] = DegToRad(-90);
  poses[1].rotation[kOSL][2] = DegToRad(45);
  poses[1].rotation[kKO][0] = DegToRad(35);
  poses[2].rotation[kUSL][1] = poses[2].rotation[kUSR][1] = DegToRad(120);
  poses[2].rotation[kUAL][1] = poses[2].rotation[kUAR][1] = DegToRad(-130);
  poses[2].rotation[kOSL][2] = poses[2].rotation[kOSR][2] = DegToRad(90);
  poses[2].rotation[kFUL][2] = DegToRad(40);
  poses[2].rotation[kHAL][1] = DegToRad(60);
  poses[3].rotation[kOAL][2] = DegToRad(60);  // arms
  poses[3].rotation[kOAR][1] = DegToRad(-60);
  poses[3].rotation[kOLW] = {DegToRad(10), DegToRad(15), DegToRad(20)};
  poses[3].rotation[kOHW] = {DegToRad(25), DegToRad(15), DegToRad(20)};
  poses[3].rotation[kFUR][2] = DegToRad(-40);
  poses[3].rotation[kHAR][2] = DegToRad(35);
  for (size_t i = 0; i < poses.size(); ++i) {
    PoseState state(model);
    state.UpdateAll(poses[i]);
    const std::vector<Eigen::Vector3f>& w = state.WorldVertices();
    for (int child = 1; child < kNumParts; ++child) {
      const int parent = Part(child).parent;
      if (!HasSurface(child) || !HasSurface(parent)) continue;
      int s0 = 0;
      while (Tpl().slices()[s0].part != child) ++s0;
      const Eigen::Matrix<double, 6, 1>& sc = Tpl().slices()[s0].mean_scales;
      const int axis = StackAxisOf(child);
      double r = 1e9;
      for (int k = 0; k < 6; ++k)
        if (k / 2 != axis) r = std::min(r, sc[k]);
      // The sternoclavicular joints lie just under the skin of the jugular notch.
      if (child == kSBL || child == kSBR) r = 15.0;
      for (const Eigen::Vector3d& p : Around(state.JointCentre(child), 0.6 * r)) {
        const double inside = std::max(Winding(w, mesh, parent, p), Winding(w, mesh, child, p));
        EXPECT_GT(inside, 0.5) << "pose " << i << " " << Part(parent).name << "-"
                               << Part(child).name << " at " << p.transpose();
      }
    }
  }
}

}  // namespace
}  // namespace umbra::body
