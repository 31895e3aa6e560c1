#include "umbra/body/shape_space.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "umbra/body/kinematics.h"
#include "umbra/testing/shared_data.h"
#include "umbra/util/error.h"

namespace umbra::body {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Synthetic measurements around the male means: a common size factor, a girth factor for
// breadths, depths and circumferences, and individual noise.
std::vector<AnsurMeasurements> SyntheticRows(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<AnsurMeasurements> rows;
  for (int i = 0; i < n; ++i) {
    const double size = 0.04 * g(rng), girth = 0.07 * g(rng);
    AnsurMeasurements m;
    for (int k = 0; k < kNumAnsurMeasurements; ++k) {
      const std::string name(AnsurColumn(k));
      const bool is_girth = name.find("circumference") != std::string::npos ||
                            name.find("breadth") != std::string::npos ||
                            name.find("depth") != std::string::npos;
      m[k] = AnsurMaleMeans()[k] * (1.0 + size + (is_girth ? girth : 0.0) + 0.015 * g(rng));
    }
    rows.push_back(m);
  }
  return rows;
}

std::vector<Shape> SyntheticShapes(int n, std::uint64_t seed) {
  std::vector<Shape> shapes;
  for (const auto& m : SyntheticRows(n, seed)) shapes.push_back(ShapeFromAnsurRow(m));
  return shapes;
}

const ShapeSpace& SyntheticSpace() {
  static const ShapeSpace space = [] {
    ShapeSpace s = ShapeSpace::Learn(SyntheticShapes(400, 7));
    s.sex = "male";
    s.source = "synthetic";
    s.stature_mean = 1756.0;
    s.stature_sd = 70.0;
    return s;
  }();
  return space;
}

// Writes an ANSUR-like CSV of the given rows (interpupillary breadth in tenths of a mm).
void WriteCsv(const fs::path& path, const std::vector<AnsurMeasurements>& rows,
              const std::string& skip_column = "", const std::string& prefix = "",
              const std::string& eol = "\n") {
  std::ofstream out(path, std::ios::binary);
  out.precision(17);
  out << prefix << "SubjectId";
  for (int k = 0; k < kNumAnsurMeasurements; ++k)
    if (AnsurColumn(k) != skip_column) out << "," << AnsurColumn(k);
  out << ",Gender,Branch" << eol;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    out << 10000 + i;
    for (int k = 0; k < kNumAnsurMeasurements; ++k) {
      if (AnsurColumn(k) == skip_column) continue;
      out << "," << (k == kInterpupillaryBreadth ? 10.0 * rows[i][k] : rows[i][k]);
    }
    out << ",Male,Combat Arms" << eol;
  }
}

double Stature(const Shape& shape, bool* from_surface = nullptr) {
  return NullPoseStature(BodyModel(shape), from_surface);
}

// Null-pose joint heights above the floor (ball of foot FBL - sole), mm.
std::map<std::string, double> JointHeights(const Shape& shape) {
  const BodyModel model(shape);
  PoseState state(model);
  PoseAngles angles;
  angles.root_translation = {0, 0, 1000};
  state.Update(angles);
  const auto p = state.JointPoints();
  const double floor = p[FindJointPoint("FBL")].z() - SoleThickness();
  std::map<std::string, double> h;
  for (const char* name : {"FUL", "USL", "OSL", "OAL", "KO", "KO0"})
    h[name] = p[FindJointPoint(name)].z() - floor;
  return h;
}

// ---------------------------------------------------------------------------------------------
TEST(ShapeMappingTest, ReferenceManGivesTable33AndTheTemplate) {
  const Shape ref = ShapeFromAnsurRow(AnsurReferenceMeans());
  const Lengths& table = MeanMaleLengths();
  for (int i = 1; i <= kNumLengths; ++i) {
    SCOPED_TRACE("l" + std::to_string(i));
    if (i == 10 || i == 15) {
      // The neck closes the chain to the measured stature.
      EXPECT_NEAR(ref.lengths[i - 1], table[i - 1], 0.01 * table[i - 1]);
    } else if (i == 18) {
      EXPECT_NEAR(ref.lengths[i - 1], table[i - 1], 1.0);  // interpupillary breadth, direct
    } else {
      EXPECT_NEAR(ref.lengths[i - 1], table[i - 1], 1e-9 * (1.0 + table[i - 1]));
    }
  }
  const Eigen::VectorXd mean = SurfaceTemplate::Get().MeanScales();
  ASSERT_EQ(ref.slice_scales.size(), mean.size());
  for (Eigen::Index i = 0; i < mean.size(); ++i)
    EXPECT_NEAR(ref.slice_scales[i] / mean[i], 1.0, 0.01) << i;  // neck slices follow l10/l15
  // The average man of ANSUR II is a little taller and stouter.
  const Shape avg = ShapeFromAnsurRow(AnsurMaleMeans());
  for (int i = 0; i < kNumLengths; ++i)
    if (table[i] > 0) {
      EXPECT_NEAR(avg.lengths[i] / table[i], 1.0, 0.05) << "l" << i + 1;
    }
  for (Eigen::Index i = 0; i < mean.size(); ++i) {
    EXPECT_GE(avg.slice_scales[i] / mean[i], 0.99) << i;
    EXPECT_LE(avg.slice_scales[i] / mean[i], 1.07) << i;
  }
}

TEST(ShapeMappingTest, ModelStatureEqualsMeasuredStature) {
  for (const auto& m : SyntheticRows(25, 3)) {
    bool from_surface = false;
    const double s = Stature(ShapeFromAnsurRow(m), &from_surface);
    // Exact with the sole convention; with a surface the lowest vertex decides.
    EXPECT_NEAR(s, m[kStature], from_surface ? 0.003 * m[kStature] : 1e-6);
  }
}

TEST(ShapeMappingTest, JointsFollowTheirLandmarks) {
  // Every subject's ankle, knee, hip and shoulder joints sit the same distance from their
  // ANSUR landmarks as the mean man's, and the top of the skull at the stature.
  const AnsurMeasurements& mean = AnsurReferenceMeans();
  auto h0 = JointHeights(ShapeFromAnsurRow(mean));
  for (const auto& m : SyntheticRows(10, 5)) {
    auto h = JointHeights(ShapeFromAnsurRow(m));
    EXPECT_NEAR(h["FUL"] - m[kLateralMalleolusHeight], h0["FUL"] - mean[kLateralMalleolusHeight],
                1e-6);
    EXPECT_NEAR(h["USL"] - m[kLateralFemoralEpicondyleHeight],
                h0["USL"] - mean[kLateralFemoralEpicondyleHeight], 1e-6);
    EXPECT_NEAR(h["OSL"] - m[kTrochanterionHeight], h0["OSL"] - mean[kTrochanterionHeight], 1e-6);
    EXPECT_NEAR(h["OAL"] - m[kAcromialHeight], h0["OAL"] - mean[kAcromialHeight], 1e-6);
    EXPECT_NEAR(h["KO0"], m[kStature], 1e-6);
    EXPECT_NEAR(h["KO0"] - h["KO"],
                m[kTragionTopOfHead] + (h0["KO0"] - h0["KO"]) - mean[kTragionTopOfHead], 1e-6);
  }
  // The reference man's joints where Table 3.3 puts them (spec README, pelvis at 1000 mm).
  const double sole = SoleThickness();
  EXPECT_NEAR(h0["OSL"], sole + 923.0, 1e-6);
  EXPECT_NEAR(h0["USL"], sole + 494.0, 1e-6);
  EXPECT_NEAR(h0["FUL"], sole + 72.0, 1e-6);
  EXPECT_GT(sole, 10.0);
  EXPECT_LT(sole, 40.0);
}

TEST(ShapeMappingTest, GirthsDriveOuterScales) {
  const auto& slices = SurfaceTemplate::Get().slices();
  if (slices.empty()) GTEST_SKIP() << "surface template has no slices yet";
  AnsurMeasurements m = AnsurReferenceMeans();
  m[kWaistCircumference] *= 1.2;
  m[kWaistBreadth] *= 1.2;
  m[kWaistDepth] *= 1.2;
  const Shape base = ShapeFromAnsurRow(AnsurReferenceMeans());
  const Shape fat = ShapeFromAnsurRow(m);
  EXPECT_EQ(fat.lengths, base.lengths);  // outer shape only
  bool lumbar_grew = false;
  for (std::size_t s = 0; s < slices.size(); ++s) {
    const auto a = base.slice_scales.segment<6>(6 * s), b = fat.slice_scales.segment<6>(6 * s);
    if (slices[s].part == kULW) {
      EXPECT_GT(b[2] / a[2], 1.19) << slices[s].name;  // n+ (depth)
      EXPECT_GT(b[4] / a[4], 1.19) << slices[s].name;  // b+ (breadth)
      lumbar_grew = true;
    }
    if (slices[s].part == kKO || slices[s].part >= kOSL) {
      EXPECT_LT((b - a).cwiseAbs().maxCoeff(), 1e-9) << slices[s].name;
    }
  }
  if (!lumbar_grew) GTEST_SKIP() << "no ULW slices in the template";
}

// ---------------------------------------------------------------------------------------------
TEST(ShapeAnsurTest, ReadsBomCrlfAndTenthsOfMillimetres) {
  const fs::path dir = testing::ScratchDir("shape_ansur_bom");
  const auto rows = SyntheticRows(3, 11);
  WriteCsv(dir / "a.csv", rows, "", "\xEF\xBB\xBF", "\r\n");
  const AnsurTable t = ReadAnsur(dir / "a.csv");
  ASSERT_EQ(t.rows.size(), 3u);
  EXPECT_EQ(t.subject_ids[1], 10001);
  for (int k = 0; k < kNumAnsurMeasurements; ++k) EXPECT_NEAR(t.rows[2][k], rows[2][k], 1e-6);
  // Latin-1 reading of a BOM, as some conversions leave it.
  WriteCsv(dir / "b.csv", rows, "", "\xC3\xAF\xC2\xBB\xC2\xBF");
  EXPECT_EQ(ReadAnsur(dir / "b.csv").rows.size(), 3u);
}

TEST(ShapeAnsurTest, MissingColumnNamesTheColumn) {
  const fs::path dir = testing::ScratchDir("shape_ansur_missing");
  WriteCsv(dir / "a.csv", SyntheticRows(2, 1), "stature");
  try {
    ReadAnsur(dir / "a.csv");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), (dir / "a.csv").string());
    EXPECT_NE(std::string(e.what()).find("\"stature\""), std::string::npos) << e.what();
  }
  WriteCsv(dir / "b.csv", SyntheticRows(2, 1), "hipbreadth");
  EXPECT_THROW(ShapesFromAnsur(dir / "b.csv"), InputError);
  EXPECT_THROW(ReadAnsur(dir / "does_not_exist.csv"), InputError);
}

TEST(ShapeAnsurTest, BadValueNamesLineAndColumn) {
  const fs::path dir = testing::ScratchDir("shape_ansur_bad");
  WriteCsv(dir / "a.csv", SyntheticRows(3, 1));
  std::ifstream in(dir / "a.csv");
  std::string header, l1, l2;
  std::getline(in, header);
  std::getline(in, l1);
  std::getline(in, l2);
  in.close();
  // Replace the stature (column 1 + kStature) of the second data row (line 3).
  std::vector<std::string> f;
  std::stringstream ss(l2);
  for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
  f[1 + kStature] = "n/a";
  std::string bad = f[0];
  for (std::size_t i = 1; i < f.size(); ++i) bad += "," + f[i];
  std::ofstream(dir / "a.csv") << header << "\n" << l1 << "\n" << bad << "\n";
  try {
    ReadAnsur(dir / "a.csv");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "line 3");
    EXPECT_NE(std::string(e.what()).find("stature"), std::string::npos) << e.what();
  }
}

TEST(ShapeAnsurTest, SubjectById) {
  const fs::path dir = testing::ScratchDir("shape_ansur_id");
  const auto rows = SyntheticRows(4, 2);
  WriteCsv(dir / "a.csv", rows);
  const Shape s = AnsurSubject(dir / "a.csv", 10002);
  EXPECT_EQ(s.lengths, ShapeFromAnsurRow(ReadAnsur(dir / "a.csv").rows[2]).lengths);
  try {
    AnsurSubject(dir / "a.csv", 42);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("42"), std::string::npos);
  }
}

TEST(ShapeAnsurTest, MeansMatchCsv) {
  const fs::path csv = testing::SharedData("anthropometry/ansur2_male.csv");
  UMBRA_REQUIRE_FILE(csv);
  const AnsurTable t = ReadAnsur(csv);
  ASSERT_EQ(t.rows.size(), 4082u);
  // The template's men: stature 1720-1780 mm, weight 70-86 kg (weightkg is in 0.1 kg).
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  int weight_col = -1, col = 0;
  std::stringstream hs(line);
  for (std::string f; std::getline(hs, f, ','); ++col)
    if (f == "weightkg") weight_col = col;
  ASSERT_GE(weight_col, 0);
  std::vector<double> weight;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::string f;
    for (int c = 0; c <= weight_col; ++c) std::getline(ls, f, ',');
    weight.push_back(std::stod(f) / 10.0);
  }
  ASSERT_EQ(weight.size(), t.rows.size());
  for (int k = 0; k < kNumAnsurMeasurements; ++k) {
    double sum = 0, group = 0;
    int n = 0;
    for (std::size_t i = 0; i < t.rows.size(); ++i) {
      sum += t.rows[i][k];
      const double st = t.rows[i][kStature];
      if (st >= 1720 && st <= 1780 && weight[i] >= 70 && weight[i] <= 86) {
        group += t.rows[i][k];
        ++n;
      }
    }
    EXPECT_EQ(n, 625);
    EXPECT_NEAR(sum / t.rows.size(), AnsurMaleMeans()[k], 1e-3) << AnsurColumn(k);
    EXPECT_NEAR(group / n, AnsurReferenceMeans()[k], 1e-3) << AnsurColumn(k);
  }
}

TEST(ShapeAnsurTest, EverySubjectGivesAValidModel) {
  for (const char* file : {"anthropometry/ansur2_male.csv", "anthropometry/ansur2_female.csv"}) {
    const fs::path csv = testing::SharedData(file);
    UMBRA_REQUIRE_FILE(csv);
    const auto shapes = ShapesFromAnsur(csv);
    const Lengths& table = MeanMaleLengths();
    for (const Shape& s : shapes) {
      for (int i = 0; i < kNumLengths; ++i) {
        if (table[i] == 0.0) {
          ASSERT_EQ(s.lengths[i], 0.0);
        } else {
          ASSERT_GT(s.lengths[i], 0.2 * table[i]) << file << " l" << i + 1;
        }
      }
      if (s.slice_scales.size() > 0) {
        ASSERT_GT(s.slice_scales.minCoeff(), 0.0) << file;
      }
    }
    // One full model build and stature per file.
    EXPECT_GT(Stature(shapes.front()), 1000.0);
  }
}

// ---------------------------------------------------------------------------------------------
TEST(ShapeSpaceTest, BasisOrthonormalEigenvaluesDescending) {
  const ShapeSpace& s = SyntheticSpace();
  const int x = s.num_components();
  ASSERT_GE(x, 1);
  EXPECT_LE(x, 20);
  EXPECT_EQ(s.basis().rows(), s.dimension());
  EXPECT_LT(
      (s.basis().transpose() * s.basis() - Eigen::MatrixXd::Identity(x, x)).cwiseAbs().maxCoeff(),
      1e-9);
  for (int i = 0; i < x; ++i) {
    EXPECT_GE(s.eigenvalues()[i], 0.0);
    if (i > 0) {
      EXPECT_LE(s.eigenvalues()[i], s.eigenvalues()[i - 1]);
    }
  }
  // 99 % criterion: the kept components reach it, one fewer would not (or the cap of 20).
  const double total = s.total_variance();
  if (x < 20) {
    EXPECT_GE(s.explained_variance(), 0.99);
    if (x > 1) {
      EXPECT_LT((s.eigenvalues().sum() - s.eigenvalues()[x - 1]) / total, 0.99);
    }
  }
}

TEST(ShapeSpaceTest, MeanIsSampleMean) {
  // Eq. 3.18; and since the mapping is affine, the mean of the shapes is the mapped mean.
  const auto shapes = SyntheticShapes(400, 7);
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(SyntheticSpace().dimension());
  for (const auto& s : shapes) mean += ShapeSpace::ToVector(s);
  mean /= static_cast<double>(shapes.size());
  EXPECT_LT((SyntheticSpace().mean() - mean).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(ShapeSpaceTest, ReconstructProjectWithinDiscardedVariance) {
  const auto shapes = SyntheticShapes(400, 7);
  const ShapeSpace& space = SyntheticSpace();
  const double discarded = space.total_variance() - space.eigenvalues().sum();
  // Mean squared residual over the training set = (N-1)/N * sum of discarded eigenvalues.
  double sum_r2 = 0.0;
  for (const auto& s : shapes) {
    const Eigen::VectorXd phi = ShapeSpace::ToVector(s);
    const Eigen::VectorXd back = ShapeSpace::ToVector(space.Reconstruct(space.Project(s)));
    const double r2 = (phi - back).squaredNorm();
    sum_r2 += r2;
    // No single sample lies further out than 6 sd of the discarded directions together.
    EXPECT_LE(r2, 36.0 * discarded + 1e-9);
  }
  EXPECT_NEAR(sum_r2 / shapes.size(), discarded * 399.0 / 400.0, 1e-6 * space.total_variance());

  // With every component kept the round trip is exact.
  ShapeSpaceOptions all;
  all.components = 10000;
  const auto few = SyntheticShapes(30, 9);
  const ShapeSpace full = ShapeSpace::Learn(few, all);
  EXPECT_LE(full.num_components(), 29);  // at most N - 1 (3.2)
  const Eigen::VectorXd phi = ShapeSpace::ToVector(few[4]);
  const Eigen::VectorXd back = ShapeSpace::ToVector(full.Reconstruct(full.Project(few[4])));
  EXPECT_LT((phi - back).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_NEAR(full.explained_variance(), 1.0, 1e-9);
}

TEST(ShapeSpaceTest, WrongSizesThrow) {
  const ShapeSpace& space = SyntheticSpace();
  EXPECT_THROW(space.Reconstruct(Eigen::VectorXd::Zero(space.num_components() + 1)), InputError);
  Shape bad;
  bad.slice_scales = Eigen::VectorXd::Ones(6 * (space.slice_count() + 1));
  EXPECT_THROW(space.Project(bad), InputError);
  EXPECT_THROW(ShapeSpace::Learn({Shape::MeanMale()}), InputError);
}

TEST(ShapeSpaceTest, SaveLoadRoundTrip) {
  const fs::path dir = testing::ScratchDir("shape_space_io");
  const ShapeSpace& a = SyntheticSpace();
  a.Save(dir / "a.json");
  const ShapeSpace b = ShapeSpace::Load(dir / "a.json");
  EXPECT_EQ(b.sex, "male");
  EXPECT_EQ(b.source, "synthetic");
  EXPECT_EQ(b.num_samples(), 400);
  EXPECT_EQ(b.dimension(), a.dimension());
  ASSERT_EQ(b.num_components(), a.num_components());
  // 7 significant digits.
  for (int i = 0; i < a.dimension(); ++i)
    EXPECT_NEAR(b.mean()[i], a.mean()[i], 5e-7 * std::abs(a.mean()[i]));
  for (int i = 0; i < a.num_components(); ++i)
    EXPECT_NEAR(b.eigenvalues()[i], a.eigenvalues()[i], 5e-7 * a.eigenvalues()[i]);
  EXPECT_NEAR(b.total_variance(), a.total_variance(), 5e-7 * a.total_variance());
  EXPECT_LT((b.basis() - a.basis()).cwiseAbs().maxCoeff(), 2e-6);
  const int x = b.num_components();
  EXPECT_LT(
      (b.basis().transpose() * b.basis() - Eigen::MatrixXd::Identity(x, x)).cwiseAbs().maxCoeff(),
      1e-12);
  // A second round trip reproduces the text.
  b.Save(dir / "b.json");
  const ShapeSpace c = ShapeSpace::Load(dir / "b.json");
  EXPECT_EQ(c.mean(), b.mean());
  EXPECT_EQ(c.eigenvalues(), b.eigenvalues());
  EXPECT_LT((c.basis() - b.basis()).cwiseAbs().maxCoeff(), 2e-6);
}

TEST(ShapeSpaceTest, CorruptFilesThrowNamingTheKey) {
  const fs::path dir = testing::ScratchDir("shape_space_corrupt");
  SyntheticSpace().Save(dir / "good.json");
  json good;
  std::ifstream(dir / "good.json") >> good;
  auto expect_key = [&](const std::function<void(json&)>& edit, const std::string& key) {
    json j = good;
    edit(j);
    std::ofstream(dir / "bad.json") << j.dump();
    try {
      ShapeSpace::Load(dir / "bad.json");
      ADD_FAILURE() << "no error for " << key;
    } catch (const InputError& e) {
      EXPECT_EQ(e.source(), (dir / "bad.json").string());
      EXPECT_EQ(e.where(), "key " + key) << e.what();
    }
  };
  expect_key([](json& j) { j.erase("mean"); }, "mean");
  expect_key([](json& j) { j["format"] = "something-else"; }, "format");
  expect_key([](json& j) { j["version"] = 2; }, "version");
  expect_key([](json& j) { j["mean"].erase(0); }, "mean");
  expect_key([](json& j) { j["mean"][3] = "x"; }, "mean[3]");
  expect_key([](json& j) { j["eigenvalues"][0] = -1.0; }, "eigenvalues[0]");
  expect_key([](json& j) { j["basis"][0].erase(0); }, "basis[0]");
  expect_key([](json& j) { j["basis"][0] = j["basis"][1]; }, "basis");
  expect_key([](json& j) { j["slice_count"] = j["slice_count"].get<int>() + 1; }, "slice_count");
  expect_key([](json& j) { j["stature_mm"] = 3; }, "stature_mm");
  std::ofstream(dir / "bad.json") << "{\"format\": \"umbra-shape-space\", ";
  EXPECT_THROW(ShapeSpace::Load(dir / "bad.json"), InputError);
  EXPECT_THROW(ShapeSpace::Load(dir / "missing.json"), InputError);
}

// ---------------------------------------------------------------------------------------------
// The spaces learned from ANSUR II.
struct Learned {
  ShapeSpace space;
  double stature_mean;
  Eigen::VectorXd sample_mean;
};

const Learned& LearnFromCsv(const std::string& sex) {
  static std::map<std::string, Learned> cache;
  auto it = cache.find(sex);
  if (it != cache.end()) return it->second;
  const fs::path csv = testing::SharedData("anthropometry/ansur2_" + sex + ".csv");
  const AnsurTable t = ReadAnsur(csv);
  std::vector<Shape> shapes;
  double stature = 0;
  for (const auto& r : t.rows) {
    shapes.push_back(ShapeFromAnsurRow(r));
    stature += r[kStature];
  }
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(ShapeSpace::ToVector(shapes[0]).size());
  for (const auto& s : shapes) mean += ShapeSpace::ToVector(s);
  Learned l{ShapeSpace::Learn(shapes), stature / t.rows.size(), mean / shapes.size()};
  return cache.emplace(sex, std::move(l)).first->second;
}

TEST(ShapeAnsurSpaceTest, MeanModelStatureMatchesAnsur) {
  double statures[2];
  int i = 0;
  for (const char* sex : {"male", "female"}) {
    UMBRA_REQUIRE_FILE(testing::SharedData(std::string("anthropometry/ansur2_") + sex + ".csv"));
    const Learned& l = LearnFromCsv(sex);
    EXPECT_LT((l.space.mean() - l.sample_mean).cwiseAbs().maxCoeff(), 1e-9);  // Eq. 3.18
    bool from_surface = false;
    const double model = Stature(l.space.MeanShape(), &from_surface);
    std::printf(
        "[ %s ] mean model stature %.1f mm (%s), ANSUR %.1f mm, %+.2f %%; %d components "
        "explain %.2f %% of %d dims\n",
        sex, model, from_surface ? "lowest vertex" : "FBL - 25 mm sole", l.stature_mean,
        100.0 * (model / l.stature_mean - 1.0), l.space.num_components(),
        100.0 * l.space.explained_variance(), l.space.dimension());
    EXPECT_NEAR(model, l.stature_mean, 0.02 * l.stature_mean) << sex;
    statures[i++] = model;
  }
  EXPECT_LT(statures[1], statures[0] - 50.0);  // women are shorter
}

// ---------------------------------------------------------------------------------------------
// The committed spaces (data/shape); these run without ../shared.
TEST(ShapeBuiltinTest, CommittedSpacesLoadAndHaveTheRightStature) {
  const ShapeSpace male = ShapeSpace::Builtin("male");
  const ShapeSpace female = ShapeSpace::Builtin("female");
  EXPECT_EQ(male.sex, "male");
  EXPECT_EQ(female.sex, "female");
  EXPECT_EQ(male.num_samples(), 4082);
  EXPECT_EQ(female.num_samples(), 1986);
  EXPECT_EQ(male.slice_count(), SurfaceTemplate::Get().num_slices());
  const double m = Stature(male.MeanShape()), f = Stature(female.MeanShape());
  EXPECT_NEAR(male.stature_mean, AnsurMaleMeans()[kStature], 0.05);
  EXPECT_NEAR(m, male.stature_mean, 0.02 * male.stature_mean);
  EXPECT_NEAR(f, female.stature_mean, 0.02 * female.stature_mean);
  EXPECT_LT(f, m);
  EXPECT_GE(male.explained_variance(), male.num_components() < 20 ? 0.99 : 0.9);
}

TEST(ShapeBuiltinTest, SamplesArePlausibleBodies) {
  for (const char* sex : {"male", "female"}) {
    const ShapeSpace space = ShapeSpace::Builtin(sex);
    std::mt19937_64 rng(2024);
    const Lengths& table = MeanMaleLengths();
    for (int i = 0; i < 100; ++i) {
      const Shape s = space.Sample(rng);
      for (int k = 0; k < kNumLengths; ++k) {
        if (table[k] == 0.0) {
          EXPECT_EQ(s.lengths[k], 0.0) << sex << " l" << k + 1;
        } else {
          EXPECT_GT(s.lengths[k], 0.0) << sex << " l" << k + 1;
        }
      }
      const double stature = Stature(s);  // builds the BodyModel (throws on bad scales)
      EXPECT_NEAR(stature, space.stature_mean, 4.0 * space.stature_sd) << sex;
    }
  }
}

TEST(ShapeBuiltinTest, SearchPathAndErrors) {
  EXPECT_THROW(ShapeSpace::Builtin("child"), InputError);
  const fs::path dir = testing::ScratchDir("shape_builtin_env");
  setenv("UMBRA_DATA_DIR", dir.c_str(), 1);
  const auto paths = ShapeSpace::BuiltinSearchPath("female");
  unsetenv("UMBRA_DATA_DIR");
  ASSERT_GE(paths.size(), 3u);
  EXPECT_EQ(paths[0], dir / "shape" / "ansur2_female.json");
  EXPECT_EQ(paths.back().filename(), "ansur2_female.json");
}

TEST(ShapeBuiltinTest, CommittedSpacesAreUpToDate) {
  const fs::path ansur = testing::SharedData("anthropometry");
  UMBRA_REQUIRE_FILE(ansur / "ansur2_female.csv");
  const fs::path dir = testing::ScratchDir("shape_regenerate");
  RegenerateShapeSpaces(ansur, dir);
  for (const char* sex : {"male", "female"}) {
    SCOPED_TRACE(sex);
    const ShapeSpace fresh = ShapeSpace::Load(dir / (std::string("ansur2_") + sex + ".json"));
    const ShapeSpace committed = ShapeSpace::Builtin(sex);
    ASSERT_EQ(fresh.dimension(), committed.dimension())
        << "stale data/shape: run `umbra model learn-shape --ansur DIR --out data/shape`";
    ASSERT_EQ(fresh.num_components(), committed.num_components());
    EXPECT_LT((fresh.mean() - committed.mean()).cwiseAbs().maxCoeff(), 1e-3);
    for (int c = 0; c < fresh.num_components(); ++c) {
      EXPECT_NEAR(fresh.eigenvalues()[c], committed.eigenvalues()[c],
                  1e-5 * fresh.eigenvalues()[0]);
      EXPECT_GT(std::abs(fresh.basis().col(c).dot(committed.basis().col(c))), 1.0 - 1e-4);
    }
  }
}

}  // namespace
}  // namespace umbra::body
