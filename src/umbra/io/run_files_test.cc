#include "umbra/io/run_files.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

#include "umbra/testing/shared_data.h"
#include "umbra/util/atomic_file.h"
#include "umbra/util/error.h"

namespace umbra::io {
namespace {

using ::testing::HasSubstr;

Checkpoint SmallCheckpoint() {
  Checkpoint c;
  c.frame = 41;
  c.states.resize(3, 2);
  c.states << 0.1, -2.5, 1e-300, std::nextafter(1.0, 2.0), -0.0, 7.0 / 3.0;
  c.weights = Eigen::Vector2d(0.25, 0.75);
  c.errors = Eigen::Vector2d(312.0, std::numeric_limits<double>::infinity());
  return c;
}

TEST(Checkpoint, RoundTripsBitForBit) {
  const Checkpoint c = SmallCheckpoint();
  const Checkpoint d = DecodeCheckpoint(EncodeCheckpoint(c), "mem");
  EXPECT_EQ(d.frame, c.frame);
  EXPECT_EQ(d.states, c.states);
  EXPECT_EQ(d.weights, c.weights);
  EXPECT_EQ(d.errors, c.errors);
  EXPECT_TRUE(std::signbit(d.states(2, 0)));  // bytes are copied, never formatted: -0 stays
}

TEST(Checkpoint, SizeFollowsTheLayoutAndNotTheRecordingsLength) {
  // 8 magic bytes, 3 int32, then dim*n states, n weights and n errors, all doubles.
  const std::string bytes = EncodeCheckpoint(SmallCheckpoint());
  EXPECT_EQ(bytes.size(), 8u + 12u + 8u * (3 * 2 + 2 + 2));
  EXPECT_EQ(bytes.substr(0, 8), "UMBRACK4");
  Checkpoint later = SmallCheckpoint();
  later.frame = 99999;
  EXPECT_EQ(EncodeCheckpoint(later).size(), bytes.size());
}

TEST(EstimateLog, RoundTripsAndDropsWhatFollowsTheCheckpoint) {
  const auto dir = testing::ScratchDir("estimate_log");
  const auto path = dir / "estimates.bin";
  {
    EstimateLogWriter log(path, 2, /*append=*/false);
    for (int f = 10; f < 15; ++f)
      log.Write({.frame = f, .error = 0.5 * f, .pose = Eigen::Vector2d(f, -1.0 / f)});
  }
  // A kill tore the last record: its first bytes only.
  const auto whole = std::filesystem::file_size(path);
  { std::ofstream(path, std::ios::app | std::ios::binary) << "xyz"; }
  const std::vector<EstimateRecord> r = ReadEstimateLog(path, 2, 10, 12);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[2].frame, 12);
  EXPECT_EQ(r[2].error, 6.0);
  EXPECT_EQ(r[2].pose, Eigen::Vector2d(12, -1.0 / 12));
  const auto record = (whole - 12) / 5;  // header: 8 magic bytes and the int32 dim
  EXPECT_EQ(std::filesystem::file_size(path), 12 + 3 * record);
  {
    EstimateLogWriter log(path, 2, /*append=*/true);
    log.Write({.frame = 13, .error = 1, .pose = Eigen::Vector2d(0, 0)});
  }
  EXPECT_EQ(ReadEstimateLog(path, 2, 10, 13).back().error, 1.0);
}

TEST(EstimateLog, BackwardLogRunsFromTheLastFrameDown) {
  // The offline mode's second pass writes frames 14, 13, ... 10.
  const auto dir = testing::ScratchDir("estimate_log_backward");
  const auto path = dir / "estimates.bin";
  {
    EstimateLogWriter log(path, 2, /*append=*/false);
    for (int f = 14; f >= 10; --f)
      log.Write({.frame = f, .error = 0.5 * f, .pose = Eigen::Vector2d(f, 0)});
  }
  const std::vector<EstimateRecord> r = ReadEstimateLog(path, 2, 14, 12, /*backward=*/true);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].frame, 14);
  EXPECT_EQ(r[2].frame, 12);
  EXPECT_EQ(r[2].error, 6.0);
  // Frames 11 and 10 came after the checkpoint's frame 12 and are gone.
  EXPECT_THAT(testing::InputErrorOf([&] { ReadEstimateLog(path, 2, 14, 11, true); }),
              HasSubstr("ends before the checkpoint's frame 11"));
  // Read forwards, the first record is in the wrong place.
  EXPECT_THAT(testing::InputErrorOf([&] { ReadEstimateLog(path, 2, 12, 14); }),
              HasSubstr("holds frame 14 where frame 12 belongs"));
}

TEST(EstimateLogBadArg, MissingFramesOtherDimOrForeignFile) {
  const auto dir = testing::ScratchDir("estimate_log_bad");
  const auto path = dir / "estimates.bin";
  EXPECT_THAT(testing::InputErrorOf([&] { ReadEstimateLog(path, 2, 0, 0); }), HasSubstr("missing"));
  {
    EstimateLogWriter log(path, 2, /*append=*/false);
    log.Write({.frame = 0, .error = 0, .pose = Eigen::Vector2d(0, 0)});
    log.Write({.frame = 2, .error = 0, .pose = Eigen::Vector2d(0, 0)});
  }
  EXPECT_THAT(testing::InputErrorOf([&] { ReadEstimateLog(path, 2, 0, 3); }),
              HasSubstr("holds frame 2 where frame 1 belongs"));
  EXPECT_THAT(testing::InputErrorOf([&] { ReadEstimateLog(path, 3, 0, 0); }),
              HasSubstr("holds poses of 2 parameters"));
  std::ofstream(path) << "not a log at all";
  EXPECT_THAT(testing::InputErrorOf([&] { ReadEstimateLog(path, 2, 0, 0); }),
              HasSubstr("not an umbra estimate log"));
}

TEST(CheckpointBadArg, TruncatedOrForeignBytesAreRefused) {
  const std::string bytes = EncodeCheckpoint(SmallCheckpoint());
  EXPECT_THAT(testing::InputErrorOf([&] { DecodeCheckpoint(bytes.substr(0, 30), "cp.bin"); }),
              HasSubstr("truncated checkpoint"));
  EXPECT_THAT(testing::InputErrorOf([&] { DecodeCheckpoint(bytes + "x", "cp.bin"); }),
              HasSubstr("truncated checkpoint"));
  EXPECT_THAT(
      testing::InputErrorOf([&] { DecodeCheckpoint("UMBRACK3" + bytes.substr(8), "cp.bin"); }),
      HasSubstr("not an umbra checkpoint"));
  EXPECT_THAT(testing::InputErrorOf([&] { ReadCheckpoint("/nonexistent/checkpoint.bin"); }),
              HasSubstr("/nonexistent/checkpoint.bin"));
}

SceneCheckpoint SmallSceneCheckpoint() {
  SceneCheckpoint c;
  c.frame = 41;
  c.subjects = {"person1", "p\xc3\xa9rson 2"};  // any bytes, spaces included
  c.people = {SmallCheckpoint(), SmallCheckpoint()};
  c.people[1].states.conservativeResize(4, 2);
  c.people[1].states.row(3) << -1e300, 0.5;
  return c;
}

TEST(SceneCheckpoint, RoundTripsBitForBit) {
  const SceneCheckpoint c = SmallSceneCheckpoint();
  const std::string bytes = EncodeSceneCheckpoint(c);
  // 8 magic bytes, frame and count; per person its name (length + bytes), dim, n and the doubles.
  EXPECT_EQ(bytes.size(), 8u + 8u + (4u + 7u + 8u + 8u * (3 * 2 + 2 + 2)) +
                              (4u + 9u + 8u + 8u * (4 * 2 + 2 + 2)));
  EXPECT_EQ(bytes.substr(0, 8), "UMBRASC1");
  const SceneCheckpoint d = DecodeSceneCheckpoint(bytes, "mem");
  EXPECT_EQ(d.frame, 41);
  EXPECT_EQ(d.subjects, c.subjects);
  ASSERT_EQ(d.people.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(d.people[k].frame, 41);
    EXPECT_EQ(d.people[k].states, c.people[k].states);
    EXPECT_EQ(d.people[k].weights, c.people[k].weights);
    EXPECT_EQ(d.people[k].errors, c.people[k].errors);
  }
}

TEST(SceneCheckpointBadArg, TruncatedOrForeignBytesAreRefused) {
  const std::string bytes = EncodeSceneCheckpoint(SmallSceneCheckpoint());
  // Every torn file (a prefix) and any extra byte is refused, never read as a smaller set.
  for (size_t n = 8; n < bytes.size(); ++n)
    EXPECT_THAT(testing::InputErrorOf([&] { DecodeSceneCheckpoint(bytes.substr(0, n), "sc"); }),
                HasSubstr("truncated or damaged checkpoint"))
        << n;
  EXPECT_THAT(testing::InputErrorOf([&] { DecodeSceneCheckpoint(bytes + "x", "sc"); }),
              HasSubstr("truncated or damaged checkpoint"));
  EXPECT_THAT(testing::InputErrorOf([&] { DecodeSceneCheckpoint("junk", "sc"); }),
              HasSubstr("not an umbra scene checkpoint"));
  // The two kinds of checkpoint.bin say which run they belong to.
  EXPECT_THAT(testing::InputErrorOf(
                  [&] { DecodeSceneCheckpoint(EncodeCheckpoint(SmallCheckpoint()), "sc"); }),
              HasSubstr("the checkpoint of a one-person run"));
  EXPECT_THAT(testing::InputErrorOf([&] { DecodeCheckpoint(bytes, "cp"); }),
              HasSubstr("the checkpoint of a scene run"));
}

TEST(FrameStats, RowHasTheHeadersColumns) {
  const std::string row = FormatFrameStats({.frame = 7, .evaluations = 31000, .retried = true});
  int commas_row = 0, commas_header = 0;
  for (char c : row) commas_row += c == ',';
  for (char c : FrameStatsHeader()) commas_header += c == ',';
  EXPECT_EQ(commas_row, commas_header);
  EXPECT_EQ(row.substr(0, 8), "7,31000,");
  EXPECT_EQ(row.back(), '\n');
  EXPECT_EQ(row.substr(row.size() - 3), ",1\n");
  // With a self-trained motion model the case is the last column.
  const std::string with_case =
      FormatFrameStats({.frame = 7, .evaluations = 31000, .retried = true, .motion_case = "known"});
  EXPECT_EQ(with_case, row.substr(0, row.size() - 1) + ",known\n");
  EXPECT_EQ(FrameStatsHeader(true), FrameStatsHeader() + ",motion_case");
}

TEST(TruncateFrameCsv, KeepsWholeRowsUpToTheFrameAndDropsATornRow) {
  const auto dir = testing::ScratchDir("truncate_csv");
  const auto path = dir / "stats.csv";
  std::ofstream(path) << "frame,a,b\n10,1,2\n11,3,4\n12,5,6\n13,7";  // 13 torn by a kill
  TruncateFrameCsv(path, 12);
  EXPECT_EQ(ReadWholeFile(path), "frame,a,b\n10,1,2\n11,3,4\n12,5,6\n");
  TruncateFrameCsv(path, 10);
  EXPECT_EQ(ReadWholeFile(path), "frame,a,b\n10,1,2\n");
  // A row torn inside its frame number has no comma after it and is dropped as well.
  std::ofstream(path) << "frame,a,b\n10,1,2\n1";
  TruncateFrameCsv(path, 99);
  EXPECT_EQ(ReadWholeFile(path), "frame,a,b\n10,1,2\n");
}

TEST(TruncateFrameCsv, BackwardKeepsTheRowsDownToTheFrame) {
  const auto dir = testing::ScratchDir("truncate_csv_backward");
  const auto path = dir / "stats.csv";
  std::ofstream(path) << "frame,a,b\n13,1,2\n12,3,4\n11,5,6\n10,7";  // 10 torn by a kill
  TruncateFrameCsv(path, 12, /*backward=*/true);
  EXPECT_EQ(ReadWholeFile(path), "frame,a,b\n13,1,2\n12,3,4\n");
}

TEST(FrameStats, ReadBackWhatWasWritten) {
  const auto dir = testing::ScratchDir("read_stats");
  const auto path = dir / "stats.csv";
  {
    FrameStatsWriter w(path, /*append=*/false);
    w.Write({.frame = 3, .evaluations = 31000, .seconds = 0.5, .estimate_error = 812.0});
    w.Write({.frame = 4, .evaluations = 12, .layers = 10, .retried = true});
  }
  const std::vector<FrameStats> rows = ReadFrameStats(path);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].frame, 3);
  EXPECT_EQ(rows[0].evaluations, 31000);
  EXPECT_EQ(rows[0].seconds, 0.5);
  EXPECT_EQ(rows[0].estimate_error, 812.0);
  EXPECT_EQ(rows[1].layers, 10);
  EXPECT_TRUE(rows[1].retried);
  {
    FrameStatsWriter w(path, /*append=*/false, /*motion_case=*/true);
    w.Write({.frame = 3, .motion_case = "known"});
  }
  EXPECT_EQ(ReadFrameStats(path).at(0).motion_case, "known");
}

TEST(FrameStatsBadArg, ForeignHeaderOrRowNamesTheLine) {
  const auto dir = testing::ScratchDir("read_stats_bad");
  const auto path = dir / "stats.csv";
  EXPECT_THAT(testing::InputErrorOf([&] { ReadFrameStats(path); }), HasSubstr("cannot be read"));
  std::ofstream(path) << "frame,a\n";
  EXPECT_THAT(testing::InputErrorOf([&] { ReadFrameStats(path); }), HasSubstr("line 1"));
  std::ofstream(path) << FrameStatsHeader() << "\n1,2,3,4,5,6,7,8,9\n1,2,x,4,5,6,7,8,9\n";
  EXPECT_THAT(testing::InputErrorOf([&] { ReadFrameStats(path); }),
              HasSubstr("line 3: field 3 'x' is not a number"));
  std::ofstream(path) << FrameStatsHeader() << "\n1,2,3\n";
  EXPECT_THAT(testing::InputErrorOf([&] { ReadFrameStats(path); }),
              HasSubstr("line 2: expected 9 comma-separated fields"));
}

TEST(RunSettings, RoundTripAndMismatchNamesTheKey) {
  const auto dir = testing::ScratchDir("run_settings");
  const nlohmann::json settings = {{"seed", 3}, {"strategy", "bihs"}};
  WriteRunSettings(dir / "run.json", settings);
  const nlohmann::json back = ReadRunSettings(dir / "run.json");
  EXPECT_EQ(back, settings);
  EXPECT_NO_THROW(CheckSameRunSettings(dir / "run.json", back, settings));
  const std::string message = testing::InputErrorOf([&] {
    CheckSameRunSettings(dir / "run.json", back, {{"seed", 4}, {"strategy", "bihs"}});
  });
  EXPECT_THAT(message, HasSubstr("key seed"));
  EXPECT_THAT(message, HasSubstr("earlier run used 3, this one 4"));
}

TEST(RunSettings, CaptureDigestIsCheckedWhenTheEarlierRunRecordedIt) {
  const auto dir = testing::ScratchDir("run_settings_digest");
  const nlohmann::json now = {{"seed", 3}, {kCaptureDigestKey, "00000000000000aa"}};
  EXPECT_NO_THROW(CheckSameRunSettings(dir / "run.json", now, now));
  // A run of an umbra before the digest: no key, no check (every other key still counts).
  EXPECT_NO_THROW(CheckSameRunSettings(dir / "run.json", {{"seed", 3}}, now));
  EXPECT_THROW(CheckSameRunSettings(dir / "run.json", {{"seed", 4}}, now), InputError);
  const std::string message = testing::InputErrorOf([&] {
    CheckSameRunSettings(dir / "run.json", {{"seed", 3}, {kCaptureDigestKey, "00000000000000bb"}},
                         now);
  });
  EXPECT_THAT(message, HasSubstr("run.json, key capture_digest"));
  EXPECT_THAT(message, HasSubstr("the capture changed since the run began"));
  EXPECT_THAT(message, HasSubstr("cannot resume"));
}

TEST(RunSettingsBadArg, MissingOrNotJson) {
  const auto dir = testing::ScratchDir("run_settings_bad");
  EXPECT_THAT(testing::InputErrorOf([&] { ReadRunSettings(dir / "run.json"); }),
              HasSubstr("missing; cannot resume"));
  std::ofstream(dir / "run.json") << "{\"seed\": ";
  EXPECT_THAT(testing::InputErrorOf([&] { ReadRunSettings(dir / "run.json"); }),
              HasSubstr("is not a JSON object"));
}

}  // namespace
}  // namespace umbra::io
