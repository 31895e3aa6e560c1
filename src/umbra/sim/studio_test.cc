// The capture studio end to end: truth consistent with the images, calibration written as
// rendered, occluder depth order, byte-identical runs, valid capture directories.
#include "umbra/sim/studio.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <opencv2/imgproc.hpp>

#include "umbra/body/shape_space.h"
#include "umbra/camera/calibration_io.h"
#include "umbra/io/capture.h"
#include "umbra/io/motion_file.h"
#include "umbra/sim/raster.h"
#include "umbra/testing/shared_data.h"
#include "umbra/util/error.h"

namespace umbra::sim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

StudioOptions Options(const std::string& motion, int frames) {
  StudioOptions o;
  o.motion = motion;
  o.frames = frames;
  o.background_frames = 2;
  return o;
}

// Whether the mask is set within `r` pixels of `px`.
bool NearMask(const cv::Mat& mask, const Eigen::Vector2d& px, int r) {
  const int x0 = static_cast<int>(std::lround(px.x())), y0 = static_cast<int>(std::lround(px.y()));
  for (int y = y0 - r; y <= y0 + r; ++y)
    for (int x = x0 - r; x <= x0 + r; ++x)
      if (x >= 0 && y >= 0 && x < mask.cols && y < mask.rows && mask.at<std::uint8_t>(y, x))
        return true;
  return false;
}

// The 28 joint centres lie inside the body, so their projections fall inside the true
// silhouette in every camera (1 px for rounding and joints close to the surface). The 9 end
// points are excluded: skull top, eyes, toe and finger tips and the line of sight are on or
// beyond the surface by definition.
TEST(Studio, TrueJointsProjectIntoTheTrueSilhouettes) {
  for (const char* motion : {"builtin:walk-circle", "builtin:bend"}) {
    StudioOptions o = Options(motion, 60);
    o.rig = "thesis-6";
    const Studio studio(o);
    for (int f = 0; f < studio.num_frames(); f += 12) {
      const auto joints = studio.TrueJoints(f);
      for (std::size_t c = 0; c < studio.rig().size(); ++c) {
        const StudioView view = studio.Render(f, static_cast<int>(c));
        EXPECT_EQ(cv::countNonZero(view.image != view.silhouette), 0) << "clean image = silhouette";
        for (int j = 0; j < body::kNumParts; ++j) {
          const Eigen::Vector2d px = studio.rig()[c].Project(joints[j]);
          EXPECT_TRUE(NearMask(view.silhouette, px, 1))
              << motion << " frame " << f << " camera " << c << " joint "
              << body::JointPointName(j);
        }
      }
    }
  }
}

TEST(Studio, WrittenCalibrationReproducesTheRendererProjection) {
  const fs::path out = testing::ScratchDir("studio_calibration") / "capture";
  StudioOptions o = Options("builtin:turn", 2);
  o.rig = "humaneva4";
  o.resolution = camera::ImageSize{320, 240};
  const Studio studio(o);
  studio.Write(out);
  const camera::Rig pose2sim = camera::ReadRig(out / "calibration" / "Calib.toml");
  const io::Capture capture = io::ReadCapture(out);
  ASSERT_EQ(pose2sim.size(), studio.rig().size());
  ASSERT_EQ(capture.rig.size(), studio.rig().size());
  const Volume& v = studio.volume();
  for (std::size_t c = 0; c < studio.rig().size(); ++c) {
    const camera::Camera xml =
        camera::ReadRig(out / "calibration" / (studio.rig()[c].name() + ".xml"))[0];
    for (int i = 0; i < 27; ++i) {
      const Eigen::Vector3d p =
          v.min + Eigen::Vector3d(i % 3, (i / 3) % 3, i / 9).cwiseProduct(v.Size()) / 2.0;
      const Eigen::Vector2d want = studio.rig()[c].Project(p);
      EXPECT_LT((xml.Project(p) - want).norm(), 1e-3);
      EXPECT_LT((pose2sim[c].Project(p) - want).norm(), 1e-3);
      EXPECT_LT((capture.rig[c].Project(p) - want).norm(), 1e-3);
    }
  }
}

TEST(Studio, TableHidesTheLegsButNotTheArms) {
  StudioOptions o = Options("builtin:wave", 1);
  o.occluder = "table";
  const Studio studio(o);
  const camera::Camera& cam = studio.rig()[0];  // the table stands in front of camera 1
  const StudioView view = studio.Render(0, 0);
  const auto j = studio.TrueJoints(0);
  auto label_at = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector2d px = cam.Project(p);
    return view.labels.at<std::uint8_t>(static_cast<int>(std::lround(px.y())),
                                        static_cast<int>(std::lround(px.x())));
  };
  for (int side : {body::kFUL, body::kFUR}) {
    const int knee = side == body::kFUL ? body::kUSL : body::kUSR;
    EXPECT_EQ(label_at(j[side]), kLabelOccluder) << "ankle behind the table";
    EXPECT_EQ(label_at(0.5 * (j[side] + j[knee])), kLabelOccluder) << "shin behind the table";
  }
  for (int p : {body::kUAL, body::kUAR, body::kOAL, body::kOAR, body::kKO, body::kOBW})
    EXPECT_EQ(label_at(j[p]), kLabelSubject) << body::JointPointName(p) << " above the table";
  // The blocking polygon recorded for camera 1 covers the hidden ankle.
  const io::Capture& capture = studio.capture();
  ASSERT_EQ(capture.scene.occluder, "table");
  ASSERT_EQ(capture.cameras[0].blocking.size(), 1u);
  std::vector<cv::Point2f> poly;
  for (const Eigen::Vector2d& p : capture.cameras[0].blocking[0])
    poly.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  const Eigen::Vector2d ankle = cam.Project(j[body::kFUL]);
  EXPECT_GT(cv::pointPolygonTest(poly, cv::Point2f(ankle.x(), ankle.y()), false), 0);
}

std::map<std::string, std::uint64_t> HashTree(const fs::path& root) {
  std::map<std::string, std::uint64_t> hashes;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file()) continue;
    std::ifstream in(e.path(), std::ios::binary);
    std::uint64_t h = 1469598103934665603ull;  // FNV-1a
    char c;
    while (in.get(c)) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
    hashes[fs::relative(e.path(), root).string()] = h;
  }
  return hashes;
}

TEST(Studio, SameSeedGivesTheSameBytes) {
  StudioOptions o = Options("builtin:walk-circle", 3);
  o.realism = "realistic";
  o.resolution = camera::ImageSize{160, 120};
  o.occluder = "chair";
  o.dynamic = "door";
  o.second_person = true;
  const fs::path a = testing::ScratchDir("studio_same_a") / "capture";
  const fs::path b = testing::ScratchDir("studio_same_b") / "capture";
  const fs::path c = testing::ScratchDir("studio_same_c") / "capture";
  Simulate(o, a);
  Simulate(o, b);
  o.seed = 2;
  Simulate(o, c);
  const auto ha = HashTree(a), hb = HashTree(b), hc = HashTree(c);
  EXPECT_GT(ha.size(), 30u);
  EXPECT_EQ(ha, hb);
  EXPECT_NE(ha.at("images/cam1/000000.jpg"), hc.at("images/cam1/000000.jpg"));
}

TEST(Studio, RealisticCaptureIsValidAndComplete) {
  const fs::path out = testing::ScratchDir("studio_realistic") / "capture";
  StudioOptions o = Options("builtin:wave", 3);
  o.realism = "realistic";
  o.resolution = camera::ImageSize{192, 144};
  o.dynamic = "box";
  o.background_frames = 30;
  const StudioSummary s = Simulate(o, out);
  EXPECT_EQ(s.frames, 3);
  EXPECT_EQ(s.cameras, 3);
  const io::Capture c = io::ReadCapture(out);
  io::ValidateCapture(c);
  EXPECT_EQ(c.realism, "realistic");
  EXPECT_EQ(c.cameras[0].background_frames, 30);
  EXPECT_EQ(c.scene.dynamic.type, "box");
  EXPECT_EQ(c.scene.dynamic.attached_to, "HAR");
  ASSERT_EQ(c.subjects.size(), 1u);
  ASSERT_TRUE(c.subjects[0].shape);
  // The rendered body is not the tracker's default one, and its clothes are looser still.
  const io::Motion truth = io::ReadMotion(out / c.groundtruth.motion);
  EXPECT_GT((truth.shape.lengths - body::Shape::MeanMale().lengths).norm(), 1.0);
  EXPECT_TRUE(c.subjects[0].shape->lengths.isApprox(truth.shape.lengths, 1e-12));
  const body::Shape rendered = io::ReadShapeFile(out / "groundtruth" / "rendered_shape.json");
  EXPECT_GT(rendered.slice_scales.sum(), 1.02 * truth.shape.slice_scales.sum());
  // The initial pose is the true first pose.
  EXPECT_TRUE(io::PoseFromFileUnits(*truth.set, c.subjects[0].initial_values)
                  .isApprox(truth.poses[0], 1e-9));
  // Colour images with the subject in them; labels and silhouettes agree.
  auto images = io::OpenFrameSource(c);
  auto labels = io::OpenFrameSource(c, io::CaptureStream::kLabels);
  auto masks = io::OpenFrameSource(c, io::CaptureStream::kSilhouettes);
  auto background = io::OpenFrameSource(c, io::CaptureStream::kBackground);
  for (int cam = 0; cam < 3; ++cam) {
    const cv::Mat img = images->Read(1, cam);
    EXPECT_EQ(img.type(), CV_8UC3);
    const cv::Mat lab = labels->Read(1, cam);
    const cv::Mat sil = masks->Read(1, cam);
    EXPECT_GT(cv::countNonZero(lab == kLabelSubject), 500);
    EXPECT_EQ(cv::countNonZero(sil != ((lab == kLabelSubject) | (lab == kLabelDynamic))), 0);
    // The empty scene differs from the frame where the subject stands, and only there (noise
    // aside).
    cv::Mat diff;
    cv::absdiff(img, background->Read(29, cam), diff);
    std::vector<cv::Mat> channels;
    cv::split(diff, channels);
    const cv::Mat changed = cv::max(cv::max(channels[0], channels[1]), channels[2]) > 30;
    EXPECT_GT(cv::countNonZero(changed & sil), 0.5 * cv::countNonZero(sil));
    // Outside the silhouette (grown by the blur and JPEG ringing) only the cast shadow on the
    // floor changes.
    cv::Mat grown;
    cv::dilate(sil, grown, cv::Mat(), cv::Point(-1, -1), 3);
    EXPECT_LT(cv::countNonZero(changed & ~grown & (lab != kLabelFloor)), 0.002 * sil.total());
    EXPECT_GT(cv::countNonZero(changed & ~grown & (lab == kLabelFloor)), 0) << "no shadow";
  }
}

TEST(Studio, RefusesBadOptionsBeforeWriting) {
  auto error = [](const StudioOptions& o) {
    try {
      Studio s(o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no InputError");
  };
  StudioOptions o = Options("builtin:wave", 2);
  o.rig = "nowhere-rig";
  EXPECT_THAT(error(o), HasSubstr("--rig"));
  o = Options("builtin:swim", 2);
  EXPECT_THAT(error(o), HasSubstr("swim"));
  o = Options("/nonexistent/clip.bvh", 2);
  EXPECT_THAT(error(o), HasSubstr("--motion"));
  o = Options("builtin:wave", 2);
  o.subject = "ansur:10027";
  o.ansur_dir = "/nonexistent/anthropometry";
  EXPECT_THAT(error(o), ::testing::AllOf(HasSubstr("--ansur"), HasSubstr("/nonexistent")));
  o = Options("builtin:wave", 2);
  o.subject = "giant";
  EXPECT_THAT(error(o), HasSubstr("--subject"));
  o = Options("builtin:wave", 2);
  o.realism = "photoreal";
  EXPECT_THAT(error(o), HasSubstr("--realism"));
  o = Options("builtin:wave", 2);
  o.resolution = camera::ImageSize{4000, 3000};
  EXPECT_THAT(error(o), HasSubstr("--resolution"));
  // An output folder holding other files is not overwritten.
  const fs::path busy = testing::ScratchDir("studio_busy");
  std::ofstream(busy / "notes.txt") << "mine";
  o = Options("builtin:wave", 1);
  try {
    Simulate(o, busy);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--out"));
  }
  EXPECT_TRUE(fs::exists(busy / "notes.txt"));
}

TEST(Studio, AnsurSubjectFromTheSharedData) {
  const fs::path dir = testing::SharedData("anthropometry");
  UMBRA_REQUIRE_FILE(dir / "ansur2_male.csv");
  const body::AnsurTable table = body::ReadAnsur(dir / "ansur2_female.csv");
  StudioOptions o = Options("builtin:wave", 1);
  o.subject = "ansur:" + std::to_string(table.subject_ids[3]);
  o.ansur_dir = dir;
  const Studio studio(o);
  EXPECT_TRUE(
      studio.truth().shape.lengths.isApprox(body::ShapeFromAnsurRow(table.rows[3]).lengths, 1e-12));
}

TEST(Studio, RetargetsABvhClip) {
  const fs::path clip = testing::SharedData("mocap/cmu/02_01_mb.bvh");
  UMBRA_REQUIRE_FILE(clip);
  StudioOptions o = Options(clip.string(), 4);
  o.start = 10;
  const Studio studio(o);
  EXPECT_EQ(studio.num_frames(), 4);
  EXPECT_EQ(studio.truth().first_frame, 10);
  EXPECT_EQ(studio.truth().set->name(), "tracking");
  EXPECT_GT(cv::countNonZero(studio.Render(0, 0).silhouette), 200);
}

TEST(Studio, SeveralPeopleWalkPastEachOtherWithTruthOfTheirOwn) {
  StudioOptions o = Options("builtin:walk-line", 30);
  o.people = 3;
  o.resolution = camera::ImageSize{192, 144};
  const Studio studio(o);
  const io::Capture& c = studio.capture();
  ASSERT_EQ(c.subjects.size(), 3u);
  EXPECT_EQ(c.subjects[0].name, "person1");
  EXPECT_EQ(c.subjects[2].name, "person3");
  // Each person's true joints project into the pixels labelled with that person (or a person
  // in front), and the people's paths: person2 walks against person1, person3 across.
  const int last = studio.num_frames() - 1;
  auto travel = [&](int person) {
    const Eigen::Vector3d d =
        studio.TrueJoints(last, person)[body::kBEC] - studio.TrueJoints(0, person)[body::kBEC];
    return Eigen::Vector2d(d.x(), d.y()).normalized();
  };
  EXPECT_LT(travel(0).dot(travel(1)), -0.9);
  EXPECT_LT(std::abs(travel(0).dot(travel(2))), 0.3);
  for (int person = 0; person < 3; ++person) {
    const StudioView v = studio.Render(0, 0);
    const std::uint8_t label = person == 0 ? kLabelSubject : kLabelPeople + person - 1;
    EXPECT_GT(cv::countNonZero(v.labels == label), 30) << "person " << person;
    const Eigen::Vector2d px = studio.rig()[0].Project(studio.TrueJoints(0, person)[body::kBEC]);
    const cv::Mat people = (v.labels == kLabelSubject) | (v.labels >= kLabelPeople);
    EXPECT_TRUE(NearMask(people, px, 1)) << "person " << person;
  }
  const fs::path out = testing::ScratchDir("studio_people");
  studio.Write(out);
  for (const char* name : {"person1", "person2", "person3"})
    EXPECT_TRUE(fs::exists(out / "groundtruth" / name / "joints.csv")) << name;
  const io::Capture back = io::ReadCapture(out);
  ASSERT_EQ(back.subjects.size(), 3u);
  EXPECT_TRUE(back.subjects[1].shape.has_value());
}

TEST(StudioBadArg, PeopleOutOfRange) {
  for (int n : {0, 10, -1}) {
    StudioOptions o = Options("builtin:wave", 1);
    o.people = n;
    try {
      Studio studio(o);
      FAIL() << "no InputError for " << n;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("--people"));
    }
  }
  StudioOptions o = Options("builtin:wave", 1);
  o.people = 2;
  o.second_person = true;
  EXPECT_THROW(Studio{o}, InputError);
}

}  // namespace
}  // namespace umbra::sim

namespace umbra::sim {
namespace {

TEST(Studio, MeanStartShapeWritesTheTruthBesideIt) {
  StudioOptions o;
  o.motion = "builtin:walk-circle";
  o.frames = 1;
  o.background_frames = 0;
  o.subject = "random-female";
  o.start_shape = "mean";
  const std::filesystem::path out = testing::ScratchDir("studio_mean_start");
  Simulate(o, out);
  const io::Capture c = io::ReadCapture(out);
  EXPECT_EQ(c.subjects[0].shape_file, "subject/start_shape.json");
  for (const char* f :
       {"groundtruth/motion.json", "groundtruth/joints.csv", "groundtruth/shape.json"})
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
}

}  // namespace
}  // namespace umbra::sim
