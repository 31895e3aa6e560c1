#include "umbra/camera/calibration_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <toml++/toml.h>

#include <Eigen/Geometry>
#include <fstream>
#include <opencv2/core.hpp>

#include "umbra/testing/shared_data.h"

namespace umbra::camera::calibration_io_test {
namespace {

namespace fs = std::filesystem;
using umbra::testing::ScratchDir;
using umbra::testing::SharedData;

constexpr ImageSize kUuSeatedSize{644, 486};

void WriteText(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

// Cameras with every parameter non-trivial, including a name that looks like a number.
Rig SyntheticRig() {
  Rig rig;
  Eigen::Matrix3d k;
  k << 1481.25, 0, 963.5, 0, 1479.75, 541.125, 0, 0, 1;
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(2.9, Eigen::Vector3d(0.3, -1, 0.2).normalized()).toRotationMatrix();
  rig.Add(
      Camera("01", 1920, 1080, k, {-0.21, 0.07, 3e-4, -7e-4, 0.011}, r, {-512.5, 233.25, 4100}));
  rig.Add(
      Camera::LookAt("side_cam-2", 1280, 720, 1000, {4000, -3000, 1500}, {0, 0, 900}, {0, 0, 1}));
  return rig;
}

Rig RealRig() { return ReadRig(SharedData("real/uu-seated"), kUuSeatedSize); }

TEST(ReadOpenCvCalibration, ReadsConfigXml) {
  const fs::path path = SharedData("real/uu-seated/cam1/config.xml");
  UMBRA_REQUIRE_FILE(path);
  const Camera cam = ReadOpenCvCalibration(path, kUuSeatedSize);
  EXPECT_EQ(cam.name(), "config");  // the file stem, as no name was given
  EXPECT_EQ(cam.width(), 644);
  EXPECT_EQ(cam.height(), 486);
  EXPECT_DOUBLE_EQ(cam.fx(), 4.9228392884038914e+02);
  EXPECT_DOUBLE_EQ(cam.fy(), 4.9468543395655621e+02);
  EXPECT_DOUBLE_EQ(cam.cx(), 3.4109828205723210e+02);
  EXPECT_DOUBLE_EQ(cam.cy(), 2.2508391042813213e+02);
  EXPECT_DOUBLE_EQ(cam.distortion().k1, -3.9005683992857343e-01);
  EXPECT_DOUBLE_EQ(cam.distortion().p2, -1.7195940830825420e-03);
  EXPECT_DOUBLE_EQ(cam.distortion().k3, -1.0728103338154787e-01);
  EXPECT_DOUBLE_EQ(cam.translation().z(), 4.1088961787109183e+03);
  EXPECT_LT((cam.RotationVector() - Eigen::Vector3d(7.7191992590399250e-01, -1.9478773450477040e+00,
                                                    1.6668130537726396e+00))
                .norm(),
            1e-12);
}

TEST(ReadOpenCvCalibration, ReadsAltSpelling) {
  for (int i = 1; i <= 4; ++i) {
    const fs::path path = SharedData("real/uu-seated/cam" + std::to_string(i) + "/config_alt.xml");
    UMBRA_REQUIRE_FILE(path);
    const Camera cam = ReadOpenCvCalibration(path, kUuSeatedSize, "alt");
    cv::FileStorage raw(path.string(), cv::FileStorage::READ);
    cv::Mat k, d, r, t;
    raw["CameraMatrix"] >> k;  // stored as float (dt f)
    raw["DistortionCoeffs"] >> d;
    raw["Rotation"] >> r;
    raw["Translation"] >> t;
    k.convertTo(k, CV_64F);
    d.convertTo(d, CV_64F);
    EXPECT_EQ(cam.name(), "alt");
    EXPECT_DOUBLE_EQ(cam.fx(), k.at<double>(0, 0));
    EXPECT_DOUBLE_EQ(cam.cy(), k.at<double>(1, 2));
    EXPECT_DOUBLE_EQ(cam.distortion().k1, d.at<double>(0));
    EXPECT_DOUBLE_EQ(cam.distortion().k3, d.at<double>(4));
    EXPECT_DOUBLE_EQ(cam.translation().x(), t.at<double>(0));
    EXPECT_NEAR(cam.RotationVector().z(), r.at<double>(2), 1e-12);
    // Its world origin is in view as well.
    EXPECT_TRUE(cam.InFront(Eigen::Vector3d::Zero()));
  }
}

TEST(ReadRig, DirectoryOfCameraFolders) {
  UMBRA_REQUIRE_FILE(SharedData("real/uu-seated/cam4/config.xml"));
  const Rig rig = RealRig();
  EXPECT_EQ(rig.Names(), (std::vector<std::string>{"cam1", "cam2", "cam3", "cam4"}));
  for (const Camera& c : rig) EXPECT_EQ(c.width(), 644);
  EXPECT_DOUBLE_EQ(rig[2].fx(), 4.8452081847128841e+02);
}

TEST(ReadRig, NaturalOrderOfFolders) {
  const fs::path dir = ScratchDir("camera_natural_order");
  const Camera base = SyntheticRig()[1];
  for (const char* n : {"cam10", "cam2", "cam1"}) {
    fs::create_directories(dir / n);
    WriteOpenCvCalibration(dir / n / "config.xml", base);
  }
  EXPECT_EQ(ReadRig(dir).Names(), (std::vector<std::string>{"cam1", "cam2", "cam10"}));
}

class OpenCvRoundTrip : public ::testing::TestWithParam<std::string> {};

TEST_P(OpenCvRoundTrip, WriteThenReadIsIdentical) {
  const fs::path dir = ScratchDir("camera_opencv_roundtrip" + GetParam());
  Rig cams = SyntheticRig();
  if (fs::exists(SharedData("real/uu-seated/cam1/config.xml"))) {
    for (const Camera& c : RealRig()) cams.Add(c);
  }
  for (const Camera& cam : cams) {
    const fs::path path = dir / (cam.name() + GetParam());
    WriteOpenCvCalibration(path, cam);
    const Camera back = ReadOpenCvCalibration(path);  // size and name come from the file
    EXPECT_TRUE(back.IsApprox(cam, 1e-9)) << path;
    EXPECT_LT((back.Project({100, 200, 300}) - cam.Project({100, 200, 300})).norm(), 1e-9);
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, OpenCvRoundTrip, ::testing::Values(".xml", ".yml", ".json"),
                         [](const auto& info) { return info.param.substr(1); });

TEST(EasyMocap, RoundTripIsIdenticalAndStoresMetres) {
  const fs::path dir = ScratchDir("camera_easymocap_roundtrip");
  Rig rig = SyntheticRig();
  if (fs::exists(SharedData("real/uu-seated/cam1/config.xml"))) {
    for (const Camera& c : RealRig()) rig.Add(c);
  }
  WriteEasyMocap(dir / "intri.yml", dir / "extri.yml", rig);
  const Rig back = ReadEasyMocap(dir / "intri.yml", dir / "extri.yml");
  EXPECT_EQ(back.Names(), rig.Names());
  EXPECT_TRUE(back.IsApprox(rig, 1e-9));
  // The files themselves hold T in metres and a consistent Rot_.
  cv::FileStorage extri((dir / "extri.yml").string(), cv::FileStorage::READ);
  cv::Mat t, rot;
  extri["T_01"] >> t;
  extri["Rot_01"] >> rot;
  EXPECT_NEAR(t.at<double>(2), 4.1, 1e-12);
  EXPECT_NEAR(rot.at<double>(1, 2), rig[0].rotation()(1, 2), 1e-15);
  // And ReadRig finds the pair from the directory or either file.
  EXPECT_TRUE(ReadRig(dir).IsApprox(rig));
  EXPECT_TRUE(ReadRig(dir / "intri.yml").IsApprox(rig));
  EXPECT_TRUE(ReadRig(dir / "extri.yml").IsApprox(rig));
}

// Files as EasyMocap's own (Python) writer produces them: quoted names, 6 decimals, no H_/W_.
TEST(EasyMocap, ReadsPythonWriterOutput) {
  const fs::path dir = ScratchDir("camera_easymocap_python");
  WriteText(dir / "intri.yml",
            "%YAML:1.0\r\n---\r\nnames:\r\n  - \"01\"\r\n  - \"02\"\r\n"
            "K_01: !!opencv-matrix\r\n  rows: 3\r\n  cols: 3\r\n  dt: d\r\n"
            "  data: [1000.000000, 0.000000, 512.000000, 0.000000, 1001.500000, 384.000000, "
            "0.000000, 0.000000, 1.000000]\r\n"
            "dist_01: !!opencv-matrix\r\n  rows: 1\r\n  cols: 5\r\n  dt: d\r\n"
            "  data: [-0.100000, 0.010000, 0.000000, 0.000000, 0.000000]\r\n"
            "K_02: !!opencv-matrix\r\n  rows: 3\r\n  cols: 3\r\n  dt: d\r\n"
            "  data: [900.000000, 0.000000, 500.000000, 0.000000, 900.000000, 380.000000, "
            "0.000000, 0.000000, 1.000000]\r\n"
            "dist_02: !!opencv-matrix\r\n  rows: 1\r\n  cols: 5\r\n  dt: d\r\n"
            "  data: [0.000000, 0.000000, 0.000000, 0.000000, 0.000000]\r\n");
  // Camera 01: only Rot_ (6 decimals: not exactly orthonormal); camera 02: only R_.
  const double c = std::cos(0.5), s = std::sin(0.5);
  char rot[256];
  std::snprintf(rot, sizeof(rot),
                "  data: [%.6f, %.6f, 0.000000, %.6f, %.6f, 0.000000, 0.000000, "
                "0.000000, 1.000000]\r\n",
                c, -s, s, c);
  WriteText(dir / "extri.yml",
            std::string("%YAML:1.0\r\n---\r\nnames:\r\n  - \"01\"\r\n  - \"02\"\r\n"
                        "Rot_01: !!opencv-matrix\r\n  rows: 3\r\n  cols: 3\r\n  dt: d\r\n") +
                rot +
                "T_01: !!opencv-matrix\r\n  rows: 3\r\n  cols: 1\r\n  dt: d\r\n"
                "  data: [0.100000, -0.200000, 3.000000]\r\n"
                "R_02: !!opencv-matrix\r\n  rows: 3\r\n  cols: 1\r\n  dt: d\r\n"
                "  data: [0.000000, 0.000000, 0.500000]\r\n"
                "T_02: !!opencv-matrix\r\n  rows: 3\r\n  cols: 1\r\n  dt: d\r\n"
                "  data: [1.000000, 0.000000, 2.500000]\r\n");
  const Rig rig = ReadEasyMocap(dir / "intri.yml", dir / "extri.yml", ImageSize{1024, 768});
  ASSERT_EQ(rig.Names(), (std::vector<std::string>{"01", "02"}));
  EXPECT_EQ(rig[0].width(), 1024);
  EXPECT_DOUBLE_EQ(rig[0].fy(), 1001.5);
  EXPECT_DOUBLE_EQ(rig[0].distortion().k2, 0.01);
  EXPECT_LT((rig[0].translation() - Eigen::Vector3d(100, -200, 3000)).norm(), 1e-9);
  EXPECT_LT((rig[1].translation() - Eigen::Vector3d(1000, 0, 2500)).norm(), 1e-9);
  // Both cameras describe the same rotation, one via Rot_ (snapped to a rotation), one via R_.
  EXPECT_LT((rig[0].rotation() - rig[1].rotation()).norm(), 2e-6);
  EXPECT_LT(
      (rig[0].rotation().transpose() * rig[0].rotation() - Eigen::Matrix3d::Identity()).norm(),
      1e-12);
}

TEST(Pose2Sim, RoundTripIsIdenticalKeepsOrderAndStoresMetres) {
  const fs::path dir = ScratchDir("camera_pose2sim_roundtrip");
  Rig rig = SyntheticRig();
  if (fs::exists(SharedData("real/uu-seated/cam1/config.xml"))) {
    for (const Camera& c : RealRig()) rig.Add(c);
  }
  // Names that do not sort in rig order, and more than nine cameras (with or without the real
  // rig's four).
  for (const char* n : {"zeta", "alpha", "m 3", "b", "a", "c10", "c11", "c12", "c13"}) {
    if (rig.size() >= 11) break;
    rig.Add(Camera::LookAt(n, 800, 600, 700, {3000, 100, 1600}, {0, 0, 1000}, {0, 0, 1}));
  }
  ASSERT_GE(rig.size(), 10u);
  const fs::path path = dir / "Calib.toml";
  WritePose2Sim(path, rig);
  const Rig back = ReadPose2Sim(path);
  EXPECT_EQ(back.Names(), rig.Names());
  EXPECT_TRUE(back.IsApprox(rig, 1e-9));
  EXPECT_TRUE(ReadRig(path).IsApprox(rig, 1e-9));

  const toml::table t = toml::parse_file(path.string());
  EXPECT_EQ(t["cam_01"]["name"].value_or(std::string()), "01");
  EXPECT_NEAR(t["cam_01"]["translation"][2].value_or(0.0), 4.1, 1e-12);
  EXPECT_EQ(t["cam_01"]["distortions"].as_array()->size(), 5u);  // k3 != 0
  EXPECT_EQ(t["cam_02"]["distortions"].as_array()->size(), 4u);  // Pose2Sim's usual 4
  EXPECT_EQ(t["cam_02"]["fisheye"].value_or(true), false);
  EXPECT_TRUE(t["metadata"].is_table());
}

// A file laid out as Pose2Sim writes them (float sizes, 4 distortions, [metadata] last).
TEST(Pose2Sim, ReadsPose2SimLayout) {
  const fs::path dir = ScratchDir("camera_pose2sim_layout");
  WriteText(dir / "Calib_board.toml",
            "[cam_B]\nname = \"back\"\nsize = [ 1080.0, 1920.0]\n"
            "matrix = [ [ 1650.5, 0.0, 540.25], [ 0.0, 1651.0, 960.75], [ 0.0, 0.0, 1.0]]\n"
            "distortions = [ -0.0125, 0.0021, 1.5e-05, -3e-06]\n"
            "rotation = [ 1.2, -0.4, 0.3]\ntranslation = [ 0.25, -0.5, 3.75]\nfisheye = false\n\n"
            "[cam_A]\nname = \"front\"\nsize = [ 640, 480]\n"
            "matrix = [ [ 500, 0, 320], [ 0, 500, 240], [ 0, 0, 1]]\n"
            "distortions = [ 0.0, 0.0, 0.0, 0.0]\n"
            "rotation = [ 0.0, 0.0, 0.0]\ntranslation = [ 0, 0, 2]\nfisheye = false\n\n"
            "[metadata]\nadjusted = false\nerror = 0.0\n");
  const Rig rig = ReadRig(dir / "Calib_board.toml");
  ASSERT_EQ(rig.Names(), (std::vector<std::string>{"back", "front"}));  // file order
  const Camera& b = rig[0];
  EXPECT_EQ(b.width(), 1080);
  EXPECT_EQ(b.height(), 1920);
  EXPECT_DOUBLE_EQ(b.cy(), 960.75);
  EXPECT_DOUBLE_EQ(b.distortion().p1, 1.5e-05);
  EXPECT_EQ(b.distortion().k3, 0.0);
  EXPECT_LT((b.translation() - Eigen::Vector3d(250, -500, 3750)).norm(), 1e-9);
  EXPECT_LT((b.RotationVector() - Eigen::Vector3d(1.2, -0.4, 0.3)).norm(), 1e-12);
  EXPECT_LT((rig[1].Project({0, 0, 0}) - Eigen::Vector2d(320, 240)).norm(), 1e-12);
}

TEST(ReadRig, SingleOpenCvFile) {
  const fs::path dir = ScratchDir("camera_single_file");
  const Camera cam = SyntheticRig()[0];
  WriteOpenCvCalibration(dir / "front.yaml", cam);
  const Rig rig = ReadRig(dir / "front.yaml");
  ASSERT_EQ(rig.size(), 1u);
  EXPECT_TRUE(rig[0].IsApprox(cam));
}

}  // namespace
}  // namespace umbra::camera::calibration_io_test
