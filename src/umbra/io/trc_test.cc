#include "umbra/io/trc.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <fstream>
#include <sstream>

#include "umbra/body/skeleton.h"
#include "umbra/io/motion_file.h"
#include "umbra/testing/shared_data.h"

namespace umbra::io::trc_test {
namespace {

using ::testing::HasSubstr;

std::vector<std::string> Lines(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

std::vector<std::string> Cells(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, '\t');) cells.push_back(c);
  if (!line.empty() && line.back() == '\t') cells.emplace_back();
  return cells;
}

// A short walk: the joint points of a motion in the null pose moving forward.
JointTrack WalkingTrack(int first, int frames) {
  Motion m;
  m.first_frame = first;
  m.fps = 25;
  for (int f = 0; f < frames; ++f) {
    Eigen::VectorXd pose = m.set->NullPose({20.0 * f, 5.0, 1000});
    pose[m.set->Find("USL.rn")] = 0.3 * f;  // the left knee bends
    m.poses.push_back(pose);
  }
  return ComputeJointTrack(m);
}

TEST(Trc, RoundTripKeepsNamesFramesAndPositions) {
  const auto dir = testing::ScratchDir("trc_roundtrip");
  const JointTrack t = WalkingTrack(3, 6);
  WriteTrc(dir / "m.trc", t, 25.0);
  const TrcFile back = ReadTrc(dir / "m.trc");
  EXPECT_EQ(back.data_rate, 25.0);
  EXPECT_EQ(back.units, "mm");
  EXPECT_EQ(back.orig_data_start_frame, 4);  // frame 3 is Frame# 4
  ASSERT_EQ(back.track.names, UmbraJointNames());
  ASSERT_EQ(back.track.num_frames(), t.num_frames());
  for (int f = 0; f < t.num_frames(); ++f) {
    EXPECT_EQ(back.track.frames[f], t.frames[f]);
    EXPECT_NEAR(back.track.times[f], t.times[f], 5e-7);  // printed with 6 decimals
    // Coordinates are printed to 0.001 mm: rounding is at most half of that.
    EXPECT_LE((back.track.positions[f] - t.positions[f]).cwiseAbs().maxCoeff(), 0.0005 + 1e-9);
  }
}

TEST(Trc, HeaderCountsMatchTheData) {
  const auto dir = testing::ScratchDir("trc_header");
  const JointTrack t = WalkingTrack(0, 7);
  WriteTrc(dir / "walk.trc", t, 50.0);
  const auto lines = Lines(dir / "walk.trc");
  ASSERT_GE(lines.size(), 6u);
  EXPECT_EQ(Cells(lines[0]),
            (std::vector<std::string>{"PathFileType", "4", "(X/Y/Z)", "walk.trc"}));
  EXPECT_EQ(lines[1],
            "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\t"
            "OrigNumFrames");
  const auto values = Cells(lines[2]);
  ASSERT_EQ(values.size(), 8u);
  const int num_frames = std::stoi(values[2]);
  const int num_markers = std::stoi(values[3]);
  EXPECT_EQ(values[4], "mm");
  EXPECT_EQ(std::stoi(values[7]), num_frames);  // OrigNumFrames

  // Names: Frame#, Time, then one name per marker over its three columns.
  std::vector<std::string> names;
  for (const auto& c : Cells(lines[3]))
    if (!c.empty()) names.push_back(c);
  ASSERT_EQ(static_cast<int>(names.size()), num_markers + 2);
  EXPECT_EQ(names[0], "Frame#");
  EXPECT_EQ(names[1], "Time");
  EXPECT_EQ(std::vector<std::string>(names.begin() + 2, names.end()), UmbraJointNames());
  // Component labels X1 Y1 Z1 ... under them, in the same columns.
  const auto labels = Cells(lines[4]);
  ASSERT_EQ(static_cast<int>(labels.size()), 2 + 3 * num_markers);
  EXPECT_EQ(labels[2], "X1");
  EXPECT_EQ(labels.back(), "Z" + std::to_string(num_markers));
  EXPECT_EQ(Cells(lines[3])[2 + 3 * 5], names[2 + 5]);  // marker 6's name above X6
  EXPECT_EQ(lines[5], "");

  int rows = 0;
  for (size_t i = 6; i < lines.size(); ++i) {
    ASSERT_EQ(static_cast<int>(Cells(lines[i]).size()), 2 + 3 * num_markers) << "line " << i + 1;
    EXPECT_EQ(std::stoi(Cells(lines[i])[0]), rows + 1);  // Frame# counts from 1
    ++rows;
  }
  EXPECT_EQ(rows, num_frames);
  EXPECT_EQ(num_frames, t.num_frames());
  EXPECT_EQ(num_markers, body::kNumJointPoints);
}

TEST(Trc, OpenSimAxesAreYUpWithZToTheRight) {
  const auto dir = testing::ScratchDir("trc_axes");
  const JointTrack t = WalkingTrack(0, 1);
  WriteTrc(dir / "m.trc", t, 25.0);
  const auto row = Cells(Lines(dir / "m.trc")[6]);
  auto marker = [&](int index) {
    return Eigen::Vector3d(std::stod(row[2 + 3 * index]), std::stod(row[3 + 3 * index]),
                           std::stod(row[4 + 3 * index]));
  };
  const Eigen::Vector3d head = marker(body::kNumParts + body::kKO0);
  const Eigen::Vector3d left_hip = marker(body::kOSL), right_hip = marker(body::kOSR);
  const Eigen::Vector3d left_toe = marker(body::kNumParts + body::kFBL0);
  const Eigen::Vector3d left_ankle = marker(body::kFUL);
  // Up is Y: the skull top's height, to the printed 0.001 mm.
  EXPECT_NEAR(head.y(), t.positions[0](2, body::kNumParts + body::kKO0), 0.0005 + 1e-9);
  EXPECT_GT(head.y(), 1700.0);
  EXPECT_LT(left_hip.z(), right_hip.z());          // Z points to the right
  EXPECT_GT(left_toe.x(), left_ankle.x() + 50.0);  // the toes point forward, X
  // A proper rotation: no mirror.
  EXPECT_NEAR(UmbraToOpenSim().determinant(), 1.0, 1e-12);
}

void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

constexpr const char* kGoodHeader =
    "PathFileType\t4\t(X/Y/Z)\tm.trc\n"
    "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\t"
    "OrigNumFrames\n";

TEST(TrcBadArg, CountsUnitsAndKeysAreChecked) {
  const auto dir = testing::ScratchDir("trc_badarg");
  const std::string labels = "Frame#\tTime\tA\t\t\tB\t\t\n\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n\n";
  const std::string row = "1\t0.0\t1\t2\t3\t4\t5\t6\n";
  WriteText(dir / "ok.trc",
            std::string(kGoodHeader) + "25\t25\t1\t2\tm\t25\t1\t1\n" + labels + row);
  const TrcFile ok = ReadTrc(dir / "ok.trc");
  ASSERT_EQ(ok.track.num_frames(), 1);
  // m -> mm, and (X, Y, Z) = (x, z, -y): x = X, y = -Z, z = Y.
  EXPECT_EQ(ok.track.positions[0].col(0), Eigen::Vector3d(1000, -3000, 2000));

  WriteText(dir / "frames.trc",
            std::string(kGoodHeader) + "25\t25\t2\t2\tmm\t25\t1\t2\n" + labels + row);
  EXPECT_THAT(testing::InputErrorOf([&] { ReadTrc(dir / "frames.trc"); }),
              HasSubstr("NumFrames is 2 but the file holds 1 rows"));
  WriteText(dir / "markers.trc",
            std::string(kGoodHeader) + "25\t25\t1\t3\tmm\t25\t1\t1\n" + labels + row);
  EXPECT_THAT(testing::InputErrorOf([&] { ReadTrc(dir / "markers.trc"); }),
              HasSubstr("line 4: expected Frame#, Time and 3 marker names"));
  WriteText(dir / "units.trc",
            std::string(kGoodHeader) + "25\t25\t1\t2\tinch\t25\t1\t1\n" + labels + row);
  EXPECT_THAT(testing::InputErrorOf([&] { ReadTrc(dir / "units.trc"); }),
              HasSubstr("Units is 'inch', expected mm, cm or m"));
  WriteText(dir / "keys.trc",
            "PathFileType\t4\t(X/Y/Z)\tm.trc\nDataRate\tCameraRate\tNumFrames\n25\t25\t1\n");
  EXPECT_THAT(testing::InputErrorOf([&] { ReadTrc(dir / "keys.trc"); }),
              HasSubstr("line 2: expected the 8 keys"));
  WriteText(dir / "row.trc", std::string(kGoodHeader) + "25\t25\t1\t2\tmm\t25\t1\t1\n" + labels +
                                 "1\t0.0\t1\t2\t3\t4\n");
  EXPECT_THAT(testing::InputErrorOf([&] { ReadTrc(dir / "row.trc"); }),
              HasSubstr("line 7: expected 8 cells"));
  WriteText(dir / "nan.trc", std::string(kGoodHeader) + "25\t25\t1\t2\tmm\t25\t1\t1\n" + labels +
                                 "1\t0.0\t1\tx\t3\t4\t5\t6\n");
  EXPECT_THAT(testing::InputErrorOf([&] { ReadTrc(dir / "nan.trc"); }),
              HasSubstr("line 7: column 4 is 'x', expected a number"));
  EXPECT_THAT(testing::InputErrorOf([&] { ReadTrc(dir / "missing.trc"); }),
              HasSubstr("cannot open the TRC file"));
  EXPECT_THAT(testing::InputErrorOf([&] { WriteTrc(dir / "w.trc", WalkingTrack(0, 1), 0.0); }),
              HasSubstr("frame rate must be positive"));
}

}  // namespace
}  // namespace umbra::io::trc_test
