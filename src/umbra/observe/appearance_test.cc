#include "umbra/observe/appearance.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <opencv2/imgproc.hpp>
#include <random>

#include "umbra/body/body_model.h"
#include "umbra/body/pose.h"
#include "umbra/math/rotation.h"
#include "umbra/observe/colour_shape_error.h"
#include "umbra/sim/raster.h"
#include "umbra/util/error.h"

namespace umbra::observe {
namespace {

int HueDistance(int a, int b) {
  const int d = std::abs(a - b) % 32;
  return std::min(d, 32 - d);
}

TEST(ColourBits, SimilarityIsSymmetricAndFollowsTheDilationTables) {
  const ColourLut lut;
  const DilationTables& t = DilationTables::Perception();
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> voxel(0, kColourVoxels - 1);
  for (int i = 0; i < 20000; ++i) {
    const HlsBins a = HlsBins::FromVoxel(voxel(rng)), b = HlsBins::FromVoxel(voxel(rng));
    const bool ab = IsSimilar(lut[a.Voxel()], lut[b.Voxel()]);
    ASSERT_EQ(ab, IsSimilar(lut[b.Voxel()], lut[a.Voxel()]));
    // Without luminance dilation, alike colours share the luminance bin; hue and saturation
    // may differ by at most the two dilations added up.
    const int ha = std::max(t.hue_by_luminance[a.l], t.hue_by_saturation[a.s]);
    const int hb = std::max(t.hue_by_luminance[b.l], t.hue_by_saturation[b.s]);
    const bool hue_ok = HueDistance(a.h, b.h) <= ha + hb;
    const bool sat_ok =
        std::abs(a.s - b.s) <= t.saturation_by_luminance[a.l] + t.saturation_by_luminance[b.l];
    ASSERT_EQ(ab, a.l == b.l && hue_ok && sat_ok) << a.Voxel() << " " << b.Voxel();
  }
  // Every voxel's hue mask has exactly the bits of its dilation radius (circular).
  for (int v = 0; v < kColourVoxels; v += 7) {
    const HlsBins b = HlsBins::FromVoxel(v);
    const int r = std::max(t.hue_by_luminance[b.l], t.hue_by_saturation[b.s]);
    ASSERT_EQ(std::popcount(lut[v].h), std::min(32, 2 * r + 1));
    ASSERT_TRUE(lut[v].h & (1u << b.h));
  }
}

TEST(ColourBits, Table51Examples) {
  const ColourLut lut;
  // 1) bright red: single bits, hue 0, luminance 128, saturation 255.
  const HlsBins red = BinsOfBgr({0, 0, 255});
  EXPECT_EQ(red.h, 0);
  EXPECT_EQ(red.l, 16);
  EXPECT_EQ(red.s, 31);
  EXPECT_EQ(lut[red.Voxel()], (ColourBits{1u, 1u << 16, 1u << 31}));
  // 2) with optional dilation: hue +-2 round the wrap, luminance +-5, saturation 29..31.
  const ColourLut loose({.extra_hue = 2, .extra_luminance = 5, .extra_saturation = 2});
  EXPECT_EQ(loose[red.Voxel()].h, 0b11000000000000000000000000000111u);
  EXPECT_EQ(loose[red.Voxel()].l, 0b00000000001111111111100000000000u);
  EXPECT_EQ(loose[red.Voxel()].s, 0b11100000000000000000000000000000u);
  // 3) very dark red (luminance 10): hue and saturation say nothing, every bit is set.
  const HlsBins dark = HlsBins{12, 10 >> 3, 170 >> 3};
  EXPECT_EQ(lut[dark.Voxel()].h, 0xFFFFFFFFu);
  EXPECT_EQ(lut[dark.Voxel()].l, 0b10u);
  EXPECT_EQ(lut[dark.Voxel()].s, 0xFFFFFFFFu);
  // Two near-black colours of any hue are alike; saturated red and green are not.
  EXPECT_TRUE(ColoursAlike(lut, {2, 4, 12}, {10, 3, 1}));
  EXPECT_FALSE(ColoursAlike(lut, {0, 0, 200}, {0, 200, 0}));
}

TEST(ColourBits, CuboidsWrapInHueOnly) {
  const ColourBits c = Cuboid(30, 1, 4, 6, 0, 2);
  EXPECT_EQ(c.h, (1u << 30) | (1u << 31) | 1u | 2u);
  EXPECT_EQ(c.l, 0b1110000u);
  EXPECT_EQ(c.s, 0b111u);
  EXPECT_THROW(Cuboid(0, 1, 5, 4, 0, 1), InputError);
  EXPECT_THROW(Cuboid(0, 32, 0, 1, 0, 1), InputError);
  EXPECT_EQ(DilateBits(1u, 1, true), 1u | 2u | (1u << 31));
  EXPECT_EQ(DilateBits(1u, 1, false), 1u | 2u);
}

TEST(CombinedWeights, MixesNormalisedShapeAndAppearanceWeights) {
  const Eigen::VectorXd es = (Eigen::VectorXd(3) << 100, 200, 300).finished();
  const Eigen::VectorXd ea = (Eigen::VectorXd(3) << 0.5, 0.1, 0.3).finished();
  const Eigen::VectorXd w = CombinedWeights(es, ea);
  EXPECT_NEAR(w[0], 0.7 * 1.0 + 0.3 * 0.0, 1e-12);
  EXPECT_NEAR(w[1], 0.7 * 0.5 + 0.3 * 1.0, 1e-12);
  EXPECT_NEAR(w[2], 0.7 * 0.0 + 0.3 * 0.5, 1e-12);
  EXPECT_THROW(CombinedWeights(es, Eigen::VectorXd(2)), InputError);
}

// A body whose every part wears one flat colour of its own, rendered by the studio's z-buffer
// renderer into four cameras round it.
class TexturedBody : public ::testing::Test {
 protected:
  TexturedBody() : state_(model_) {
    angles_.root_translation = {0, 0, 1000};
    angles_.rotation[body::kOAR][1] = math::DegToRad(-50);
    angles_.rotation[body::kOSL][1] = math::DegToRad(30);
    // A pose the tracking set can represent exactly.
    const body::ParameterSet& set = body::ParameterSet::Get("tracking");
    angles_ = set.ToAngles(set.FromAngles(angles_));
    state_.Update(angles_);
    for (int i = 0; i < 4; ++i) {
      const double a = math::DegToRad(45 + 90 * i);
      rig_.Add(camera::Camera::LookAt("c" + std::to_string(i), 320, 240, 330.0,
                                      {3500 * std::cos(a), 3500 * std::sin(a), 1500}, {0, 0, 950},
                                      {0, 0, 1}));
    }
  }

  // A saturated mid-luminance colour per part, hues spread round the circle.
  static cv::Vec3f PartColour(int part) {
    cv::Mat hls(1, 1, CV_8UC3, cv::Scalar((part * 9 * 256 / 28) % 256, 128, 230)), bgr;
    cv::cvtColor(hls, bgr, cv::COLOR_HLS2BGR_FULL);
    const cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
    return {float(c[0]), float(c[1]), float(c[2])};
  }

  // The colours (VoxelImage) and the silhouettes (non-black pixels) of the true pose.
  void Observe(std::vector<cv::Mat>& voxels, std::vector<image::Mask>& fg) {
    for (size_t c = 0; c < rig_.size(); ++c) {
      const cv::Mat img = Image(static_cast<int>(c), state_);
      voxels.push_back(VoxelImage(img));
      cv::Mat grey;
      cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
      fg.push_back(image::Mask::FromMat(grey > 0));
    }
  }

  cv::Mat Image(int cam, const body::PoseState& state) {
    const body::SurfaceTemplate& layout = body::SurfaceTemplate::Get();
    sim::Mesh mesh;
    mesh.vertices = const_cast<body::PoseState&>(state).WorldVertices();
    mesh.triangles = model_.surface().triangles;
    mesh.colours.resize(mesh.vertices.size());
    for (int p = 0; p < body::kNumParts; ++p)
      for (int v = layout.part_first_vertex(p);
           v < layout.part_first_vertex(p) + layout.part_num_vertices(p); ++v)
        mesh.colours[v] = PartColour(p);
    sim::Canvas canvas(rig_[cam].width(), rig_[cam].height());
    sim::DrawMesh(rig_[cam], mesh, canvas);
    cv::Mat out(canvas.height, canvas.width, CV_8UC3);
    for (int i = 0; i < canvas.width * canvas.height; ++i) {
      const cv::Vec3f c = canvas.colour[i];
      out.at<cv::Vec3b>(i / canvas.width, i % canvas.width) =
          cv::Vec3b(cv::saturate_cast<uchar>(c[0]), cv::saturate_cast<uchar>(c[1]),
                    cv::saturate_cast<uchar>(c[2]));
    }
    return out;
  }

  void Learn(TriangleColours& colours) {
    for (size_t c = 0; c < rig_.size(); ++c) {
      render::TriangleIndexImage index(rig_[c].width(), rig_[c].height());
      render::TriangleIndexScratch scratch;
      render::RenderTriangleIndex(rig_[c], state_.WorldVertices(), model_.surface(),
                                  body::PartMask().set(), index, scratch);
      colours.Learn(rig_[c], state_.WorldVertices(), model_.surface(), index,
                    VoxelImage(Image(static_cast<int>(c), state_)));
    }
  }

  body::BodyModel model_;
  body::PoseState state_;
  body::PoseAngles angles_;
  camera::Rig rig_;
};

TEST_F(TexturedBody, LearnsEachTrianglesColour) {
  TriangleColours colours;
  Learn(colours);
  ASSERT_GT(colours.num_learned(), colours.num_triangles() / 2);
  const ColourLut lut;
  int learned = 0, right = 0, confused = 0;
  for (int t = 0; t < colours.num_triangles(); ++t) {
    if (colours.samples(t) == 0) continue;
    ++learned;
    const int part = render::TrianglePart(t);
    const cv::Vec3f own = PartColour(part);
    right += IsSimilar(lut.Of(cv::Vec3b(own[0], own[1], own[2])), colours.Distribution(t));
    // Another part's colour, far round the hue circle, is not taken for this one.
    const cv::Vec3f other = PartColour((part + 14) % body::kNumParts);
    confused += IsSimilar(lut.Of(cv::Vec3b(other[0], other[1], other[2])), colours.Distribution(t));
  }
  // Triangles on part borders see a neighbour's pixels too (the rasterisers' edges differ by a
  // pixel); nearly all learn their own colour.
  EXPECT_GT(right, 0.97 * learned);
  EXPECT_LT(confused, 0.02 * learned);
}

TEST_F(TexturedBody, AppearanceErrorSeesWhereTheFacePoints) {
  TriangleColours colours;
  Learn(colours);
  const ColourLut lut;
  const body::ParameterSet& set = body::ParameterSet::Get("tracking");
  // The true pose in the tracking set, and the head turned by 90 degrees.
  Eigen::VectorXd truth = set.FromAngles(angles_);
  body::PoseAngles turned_angles = angles_;
  turned_angles.rotation[body::kKO][2] += math::DegToRad(90);
  Eigen::VectorXd turned = set.FromAngles(turned_angles);
  std::vector<cv::Mat> voxels;
  std::vector<image::Mask> fg;
  Observe(voxels, fg);
  SilhouetteError shape(model_, set, rig_, 0.0f);
  shape.SetFrame(fg);
  ColourShapeError both(shape, model_, set, rig_, colours, lut, {});
  both.SetFrame(voxels);
  const double at_truth = both.AppearanceError(truth);
  const double at_turned = both.AppearanceError(turned);
  EXPECT_LT(at_truth, 0.05);
  EXPECT_GT(at_turned, at_truth + 0.2);
  // The combined error adds the colour term only for partial models that draw the head.
  auto scratch = both.NewScratch();
  auto shape_scratch = shape.NewScratch();
  const body::PartMask head = body::PartMask().set(body::kKO);
  const body::PartMask legs = body::PartMask().set(body::kOSL).set(body::kUSL);
  EXPECT_DOUBLE_EQ(both.Error(turned, legs, *scratch), shape.Error(turned, legs, *shape_scratch));
  EXPECT_GT(both.Error(turned, head, *scratch) - shape.Error(turned, head, *shape_scratch), 10.0);
}

TEST_F(TexturedBody, CoarseLevelsScoreTheSilhouetteAlone) {
  TriangleColours colours;
  Learn(colours);
  const ColourLut lut;
  const body::ParameterSet& set = body::ParameterSet::Get("tracking");
  body::PoseAngles turned_angles = angles_;
  turned_angles.rotation[body::kKO][2] += math::DegToRad(90);
  const Eigen::VectorXd turned = set.FromAngles(turned_angles);
  std::vector<cv::Mat> voxels;
  std::vector<image::Mask> fg;
  Observe(voxels, fg);
  SilhouetteError shape(model_, set, rig_, 0.0f, /*levels=*/3);
  shape.SetFrame(fg);
  ColourShapeError both(shape, model_, set, rig_, colours, lut, {});
  both.SetFrame(voxels);
  EXPECT_EQ(both.Levels(), 3);
  const body::PartMask head = body::PartMask().set(body::kKO);
  auto scratch = both.NewScratch();
  auto shape_scratch = shape.NewScratch();
  for (int level : {1, 2}) {
    scratch->level = shape_scratch->level = level;
    EXPECT_DOUBLE_EQ(both.Error(turned, head, *scratch), shape.Error(turned, head, *shape_scratch))
        << level;
  }
  // Back at full detail the colour term returns (the turned face's dissimilar pixels).
  scratch->level = shape_scratch->level = 0;
  EXPECT_GT(both.Error(turned, head, *scratch) - shape.Error(turned, head, *shape_scratch), 10.0);
}

}  // namespace
}  // namespace umbra::observe
