#include "umbra/sim/appearance.h"

#include <array>
#include <cmath>
#include <cstdio>

#include "umbra/math/rotation.h"
#include "umbra/sim/scene.h"

namespace umbra::sim {
namespace {

using body::SurfaceTemplate;

constexpr double kSkinAmbient = 0.45;
constexpr double kSkinDiffuse = 0.62;

Region PartRegion(int part) {
  switch (part) {
    case body::kBEC:
    case body::kOSL:
    case body::kUSL:
    case body::kOSR:
    case body::kUSR:
      return Region::kTrousers;
    case body::kFUL:
    case body::kFBL:
    case body::kFUR:
    case body::kFBR:
      return Region::kShoes;
    case body::kOHW:
    case body::kKO:
    case body::kUAL:
    case body::kHAL:
    case body::kFIL:
    case body::kUAR:
    case body::kHAR:
    case body::kFIR:
      return Region::kSkin;
    default:
      return Region::kShirt;  // lumbar and thoracic spine, thorax, clavicles, upper arms
  }
}

// Stacking axis of a part's slices (surface.cc: the thorax stacks along n).
int StackAxis(int part) { return part == body::kBRK ? 1 : 0; }

std::string Hex(const cv::Vec3f& bgr) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", static_cast<int>(bgr[2]),
                static_cast<int>(bgr[1]), static_cast<int>(bgr[0]));
  return buf;
}

template <std::size_t N>
cv::Vec3f Pick(const std::array<cv::Vec3f, N>& palette, std::uint64_t h) {
  return palette[h % N];
}

// Area-weighted normals of each part's closed mesh, in the part frames, with the component
// along the stacking axis damped (cap vertices keep theirs).
std::vector<Eigen::Vector3f> ShadingNormals(const std::vector<Eigen::Vector3f>& local) {
  const SurfaceTemplate& t = SurfaceTemplate::Get();
  std::vector<Eigen::Vector3f> n(local.size(), Eigen::Vector3f::Zero());
  for (const Eigen::Vector3i& tri : t.triangles()) {
    const Eigen::Vector3f f = (local[tri[1]] - local[tri[0]]).cross(local[tri[2]] - local[tri[0]]);
    for (int k = 0; k < 3; ++k) n[tri[k]] += f;
  }
  for (int v = 0; v < t.num_vertices(); ++v) {
    const int part = t.slices()[t.vertex_slice()[v]].part;
    const int stack = StackAxis(part);
    const Eigen::Vector3d& rel = t.relative_vertices()[v];
    const bool cap = std::abs(rel[(stack + 1) % 3]) + std::abs(rel[(stack + 2) % 3]) == 0;
    if (!cap) n[v][stack] *= 0.3f;
    const float norm = n[v].norm();
    if (norm > 0) n[v] /= norm;
  }
  return n;
}

}  // namespace

Region VertexRegion(int vertex) {
  const SurfaceTemplate& t = SurfaceTemplate::Get();
  const int slice = t.vertex_slice()[vertex];
  const int part = t.slices()[slice].part;
  if (part != body::kKO) return PartRegion(part);
  int first = slice;
  while (first > 0 && t.slices()[first - 1].part == part) --first;
  const int rank = slice - first;
  const Eigen::Vector3d& rel = t.relative_vertices()[vertex];
  const int last = [&] {
    int l = slice;
    while (l + 1 < t.num_slices() && t.slices()[l + 1].part == part) ++l;
    return l - first;
  }();
  // KO's t points up and n forwards (the face); b is sideways.
  if (rank >= last - 1 || rel.x() > 0.5) return Region::kHair;  // crown and top cap
  if (rank >= last - 2 && rel.y() < 0.3) return Region::kHair;  // above the forehead
  if (rank >= 2 && rel.y() < -0.2) return Region::kHair;        // back of the head
  return Region::kSkin;
}

Appearance PlainAppearance(const body::BodyModel& model) {
  Appearance a;
  a.local_vertices = model.surface().local_vertices;
  a.local_normals = ShadingNormals(a.local_vertices);
  a.albedo.assign(a.local_vertices.size(), cv::Vec3f(255, 255, 255));
  a.slice_scales = model.shape().slice_scales;
  a.description = "the model surface (no clothing)";
  return a;
}

Appearance ClothedAppearance(const body::BodyModel& model, std::uint64_t seed) {
  const SurfaceTemplate& t = SurfaceTemplate::Get();
  const body::Shape& shape = model.shape();
  // Widened slices: one factor per garment (5-15 %), so that neighbouring parts match.
  const double shirt_factor = 1.05 + 0.10 * UnitFromHash(MixSeeds(seed, 0xC107, 1));
  const double trousers_factor = 1.05 + 0.10 * UnitFromHash(MixSeeds(seed, 0xC107, 2));
  Eigen::VectorXd scales = shape.slice_scales;
  for (int s = 0; s < t.num_slices(); ++s) {
    const int part = t.slices()[s].part;
    const Region r = PartRegion(part);
    if (r != Region::kShirt && r != Region::kTrousers) continue;
    const double f = r == Region::kShirt ? shirt_factor : trousers_factor;
    const int stack = StackAxis(part);
    for (int axis = 0; axis < 3; ++axis) {
      if (axis == stack) continue;
      scales[6 * s + 2 * axis] *= f;
      scales[6 * s + 2 * axis + 1] *= f;
    }
  }
  const body::SurfaceMesh widened = body::SurfaceMesh::Build(shape.lengths, scales);

  Appearance a;
  a.slice_scales = scales;
  a.local_vertices = widened.local_vertices;
  // Folds: a smooth low-frequency field over the null-pose body (wavelengths 30-50 cm, +-4 %)
  // scales each clothing vertex's distance from its slice centre. Evaluated in the null pose,
  // it is continuous across overlapping parts.
  body::PoseState null_pose(model);
  body::PoseAngles angles;
  angles.root_translation = {0, 0, 1000};
  null_pose.UpdateAll(angles);
  std::vector<Eigen::Vector3f> rest;
  PosedVertices(null_pose, widened.local_vertices, rest);
  struct Wave {
    Eigen::Vector3d k1, k2;  // wave vectors, rad/mm
    double p1, p2;
  };
  auto make_wave = [&](std::uint64_t which) {
    auto direction = [&](std::uint64_t h) {
      const double z = 2 * UnitFromHash(MixSeeds(h, 1)) - 1,
                   phi = 2 * math::kPi * UnitFromHash(MixSeeds(h, 2));
      const double r = std::sqrt(1 - z * z);
      return Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z);
    };
    const std::uint64_t h = MixSeeds(seed, 0xF01D, which);
    Wave w;
    w.k1 = direction(MixSeeds(h, 3)) *
           (2 * math::kPi / (300.0 + 200.0 * UnitFromHash(MixSeeds(h, 4))));
    w.k2 = direction(MixSeeds(h, 5)) *
           (2 * math::kPi / (300.0 + 200.0 * UnitFromHash(MixSeeds(h, 6))));
    w.p1 = 2 * math::kPi * UnitFromHash(MixSeeds(h, 7));
    w.p2 = 2 * math::kPi * UnitFromHash(MixSeeds(h, 8));
    return w;
  };
  const Wave shirt_wave = make_wave(1), trousers_wave = make_wave(2);
  std::vector<Eigen::Vector3d> origins(t.num_slices());
  for (int s = 0; s < t.num_slices(); ++s)
    for (int axis = 0; axis < 3; ++axis)
      origins[s][axis] = t.slices()[s].origin[axis].Evaluate(shape.lengths);
  for (int v = 0; v < t.num_vertices(); ++v) {
    const int s = t.vertex_slice()[v];
    const int part = t.slices()[s].part;
    const Region r = VertexRegion(v);
    if (r != Region::kShirt && r != Region::kTrousers) continue;
    const Wave& w = r == Region::kShirt ? shirt_wave : trousers_wave;
    const Eigen::Vector3d p = rest[v].cast<double>();
    const double wave = 0.04 * std::sin(w.k1.dot(p) + w.p1) * std::sin(w.k2.dot(p) + w.p2);
    const int stack = StackAxis(part), u = (stack + 1) % 3, q = (stack + 2) % 3;
    Eigen::Vector3d d = a.local_vertices[v].cast<double>() - origins[s];
    d[u] *= 1 + wave;
    d[q] *= 1 + wave;
    a.local_vertices[v] = (origins[s] + d).cast<float>();
  }

  a.local_normals = ShadingNormals(a.local_vertices);

  // Colours (BGR).
  static const std::array<cv::Vec3f, 10> kShirts = {
      cv::Vec3f(45, 45, 175),   cv::Vec3f(160, 95, 40),  cv::Vec3f(60, 135, 60),
      cv::Vec3f(205, 205, 200), cv::Vec3f(50, 170, 205), cv::Vec3f(110, 110, 110),
      cv::Vec3f(40, 110, 215),  cv::Vec3f(120, 50, 105), cv::Vec3f(150, 140, 60),
      cv::Vec3f(70, 70, 120)};
  static const std::array<cv::Vec3f, 6> kTrousers = {
      cv::Vec3f(115, 70, 40), cv::Vec3f(38, 38, 40), cv::Vec3f(105, 150, 170),
      cv::Vec3f(85, 85, 88),  cv::Vec3f(75, 45, 30), cv::Vec3f(50, 80, 100)};
  static const std::array<cv::Vec3f, 6> kSkins = {
      cv::Vec3f(150, 175, 225), cv::Vec3f(125, 155, 205), cv::Vec3f(95, 125, 175),
      cv::Vec3f(65, 90, 130),   cv::Vec3f(170, 192, 235), cv::Vec3f(110, 140, 190)};
  static const std::array<cv::Vec3f, 5> kHair = {cv::Vec3f(25, 25, 30), cv::Vec3f(30, 50, 80),
                                                 cv::Vec3f(80, 150, 195), cv::Vec3f(145, 145, 150),
                                                 cv::Vec3f(30, 40, 120)};
  static const std::array<cv::Vec3f, 4> kShoes = {cv::Vec3f(30, 30, 32), cv::Vec3f(215, 215, 220),
                                                  cv::Vec3f(40, 60, 100), cv::Vec3f(120, 60, 30)};
  const cv::Vec3f shirt = Pick(kShirts, MixSeeds(seed, 1));
  const cv::Vec3f trousers = Pick(kTrousers, MixSeeds(seed, 2));
  const cv::Vec3f skin = Pick(kSkins, MixSeeds(seed, 3));
  const cv::Vec3f hair = Pick(kHair, MixSeeds(seed, 4));
  const cv::Vec3f shoes = Pick(kShoes, MixSeeds(seed, 5));
  a.albedo.resize(t.num_vertices());
  for (int v = 0; v < t.num_vertices(); ++v) {
    cv::Vec3f c;
    switch (VertexRegion(v)) {
      case Region::kShirt:
        c = shirt;
        break;
      case Region::kTrousers:
        c = trousers;
        break;
      case Region::kSkin:
        c = skin;
        break;
      case Region::kHair:
        c = hair;
        break;
      case Region::kShoes:
        c = shoes;
        break;
    }
    // Fabric and skin are not perfectly uniform.
    a.albedo[v] = c * static_cast<float>(0.94 + 0.12 * UnitFromHash(MixSeeds(seed, 0xC0102, v)));
  }
  a.description = "shirt " + Hex(shirt) + ", trousers " + Hex(trousers) + ", skin " + Hex(skin) +
                  ", hair " + Hex(hair) + ", shoes " + Hex(shoes);
  return a;
}

void PosedVertices(const body::PoseState& state, const std::vector<Eigen::Vector3f>& local,
                   std::vector<Eigen::Vector3f>& world,
                   const std::vector<Eigen::Vector3f>* local_normals,
                   std::vector<Eigen::Vector3f>* world_normals) {
  const body::SurfaceMesh& mesh = state.model().surface();
  const SurfaceTemplate& layout = *mesh.layout;
  world.resize(local.size());
  const bool normals = local_normals && world_normals;
  if (normals) world_normals->resize(local.size());
  for (int part = 0; part < body::kNumParts; ++part) {
    const int first = layout.part_first_vertex(part);
    const int count = layout.part_num_vertices(part);
    if (count == 0) continue;
    const bool torsion = body::Part(part).torsion;
    int current = -1;
    Eigen::Matrix3f rot = state.frame(part).linear().cast<float>();
    const Eigen::Vector3f origin = state.frame(part).translation().cast<float>();
    for (int v = first; v < first + count; ++v) {
      if (torsion && mesh.vertex_slice[v] != current) {
        current = mesh.vertex_slice[v];
        rot = state.TwistedFrame(part, mesh.slice_tau[current]).linear().cast<float>();
      }
      world[v] = rot * local[v] + origin;
      if (normals) (*world_normals)[v] = rot * (*local_normals)[v];
    }
  }
}

Mesh PersonMesh(const std::vector<Eigen::Vector3f>& world,
                const std::vector<Eigen::Vector3f>& normals, const body::SurfaceMesh& surface,
                const std::vector<cv::Vec3f>& albedo, const Eigen::Vector3d& light, Label label) {
  Mesh m;
  m.vertices = world;
  m.triangles = surface.triangles;
  m.default_label = label;
  const Eigen::Vector3f l = light.cast<float>();
  m.colours.resize(world.size());
  for (std::size_t v = 0; v < world.size(); ++v) {
    const float lambert = std::max(0.0f, normals[v].dot(l));
    const float sky = 0.08f * normals[v].z();  // a little light from above
    m.colours[v] = albedo[v] * static_cast<float>(kSkinAmbient + sky + kSkinDiffuse * lambert);
  }
  return m;
}

}  // namespace umbra::sim
