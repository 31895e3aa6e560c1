// How the capture studio dresses and draws a person (the `realistic` mode of 4.6.1's set-up).
//
// The clothed surface is the subject's own surface (3.1.2) with its clothing slices widened by
// 5-15 % (loose clothes) and a low-frequency wavy radial perturbation (folds), so the tracker's
// model never fits exactly. Colours follow body regions: shirt (torso and upper arms), trousers
// (pelvis and legs), skin (neck, face, forearms, hands), hair (top and back of the head), shoes
// (feet and toes).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "umbra/body/kinematics.h"
#include "umbra/sim/raster.h"

namespace umbra::sim {

enum class Region : std::uint8_t { kShirt, kTrousers, kSkin, kHair, kShoes };

// The region of a template vertex.
Region VertexRegion(int vertex);

struct Appearance {
  std::vector<Eigen::Vector3f> local_vertices;  // in their part frames (before torsion), mm
  // Shading normals in the part frames: the surface normal with most of its component along
  // the part's stacking axis removed, so that the overlapping ends of neighbouring parts (3.1.2)
  // shade alike instead of showing bands.
  std::vector<Eigen::Vector3f> local_normals;
  std::vector<cv::Vec3f> albedo;  // per vertex, BGR 0..255
  Eigen::VectorXd slice_scales;   // the (widened) scales of the drawn surface
  std::string description;        // e.g. "shirt #1e3c8c, trousers ..."
};

// The model's own surface in one flat colour: the `clean` set-up.
Appearance PlainAppearance(const body::BodyModel& model);

// Loose clothes and region colours for `model`, every choice drawn from `seed`.
Appearance ClothedAppearance(const body::BodyModel& model, std::uint64_t seed);

// World positions of `local` (per template vertex) in the pose of `state`: the vertex transform
// of PoseState::WorldVertices (Eq. 3.7 with torsion, Eq. 3.16). With `local_normals` given, also
// rotates them into `world_normals`.
void PosedVertices(const body::PoseState& state, const std::vector<Eigen::Vector3f>& local,
                   std::vector<Eigen::Vector3f>& world,
                   const std::vector<Eigen::Vector3f>* local_normals = nullptr,
                   std::vector<Eigen::Vector3f>* world_normals = nullptr);

// A shaded mesh of a posed person: Lambertian light `light` (unit vector towards the light) on
// the per-vertex `normals`, plus ambient and a little sky light.
Mesh PersonMesh(const std::vector<Eigen::Vector3f>& world,
                const std::vector<Eigen::Vector3f>& normals, const body::SurfaceMesh& surface,
                const std::vector<cv::Vec3f>& albedo, const Eigen::Vector3d& light, Label label);

}  // namespace umbra::sim
