// Label files: range and frame files round-trip, overlapping ranges (the later wins), clip
// tables converted to motion frames.
#include "umbra/learn/labels.h"

#include <gtest/gtest.h>

#include <fstream>

#include "umbra/testing/shared_data.h"

namespace umbra::learn {
namespace {

TEST(Labels, RangesExpandToFramesWithTheLaterRangeWinning) {
  const std::vector<LabelRange> ranges = {
      {"trunk", "walk", 0, 9}, {"trunk", "turn", 5, 7}, {"left_hand", "reach", 3, 4}};
  const FrameLabels f = RangesToFrames(ranges, 2, 10);
  ASSERT_EQ(f.tracks, (std::vector<std::string>{"trunk", "left_hand"}));
  ASSERT_EQ(f.num_frames(), 10);
  EXPECT_EQ(f.At(0, 2), "walk");
  EXPECT_EQ(f.At(0, 5), "turn");
  EXPECT_EQ(f.At(0, 8), "walk");
  EXPECT_EQ(f.At(1, 3), "reach");
  EXPECT_EQ(f.At(1, 5), "");
  EXPECT_EQ(f.At(0, 12), "");  // outside
  const auto back = FramesToRanges(f);
  ASSERT_EQ(back.size(), 4u);
  EXPECT_EQ(back[0].label, "walk");
  EXPECT_EQ(back[0].first, 2);
  EXPECT_EQ(back[0].last, 4);
  EXPECT_EQ(back[1].label, "turn");
  EXPECT_EQ(back[2].first, 8);
  EXPECT_EQ(back[2].last, 9);
}

TEST(Labels, FilesRoundTrip) {
  const auto dir = testing::ScratchDir("labels_roundtrip");
  const std::vector<LabelRange> ranges = {{"trunk", "walk", 0, 9}, {"right_hand", "wave", 4, 6}};
  WriteLabelRanges(dir / "r.csv", ranges);
  const auto r = ReadLabelRanges(dir / "r.csv");
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[1].track, "right_hand");
  EXPECT_EQ(r[1].last, 6);
  const FrameLabels f = RangesToFrames(r, 0, 12);
  WriteFrameLabels(dir / "f.csv", f);
  const FrameLabels g = ReadFrameLabels(dir / "f.csv");
  EXPECT_EQ(g.tracks, f.tracks);
  EXPECT_EQ(g.frames, f.frames);
  EXPECT_EQ(g.labels, f.labels);
  // ReadAnyLabels tells them apart.
  EXPECT_EQ(ReadAnyLabels(dir / "f.csv").labels, f.labels);
  EXPECT_EQ(ReadAnyLabels(dir / "r.csv").At(1, 5), "wave");
}

TEST(Labels, RangeFilesWithoutTrackUseTheDefaultTrack) {
  const auto dir = testing::ScratchDir("labels_default");
  std::ofstream(dir / "r.csv") << "label,first_frame,last_frame\r\nkick,3,8\r\n\r\n";
  const auto r = ReadLabelRanges(dir / "r.csv");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].track, kDefaultTrack);
  EXPECT_EQ(r[0].label, "kick");
}

TEST(Labels, ClipTablesUseTheManifestOffsets) {
  const auto dir = testing::ScratchDir("labels_clips");
  std::ofstream(dir / "labels.csv") << "clip,label,first_frame_120fps,last_frame_120fps\n"
                                    << "01_01,walk,122,241\n02_02,run,0,120\n";
  std::ofstream(dir / "manifest.csv") << "clip,fps,file_frame_offset_120fps\n01_01,60,2\n";
  const auto t = ReadClipLabels(dir / "labels.csv");
  ASSERT_EQ(t.size(), 2u);
  EXPECT_DOUBLE_EQ(t.at("01_01")[0].start_s, 1.0);
  EXPECT_DOUBLE_EQ(t.at("01_01")[0].end_s, 239.0 / 120);
  EXPECT_DOUBLE_EQ(t.at("02_02")[0].end_s, 1.0);
  // At 25 fps with the motion starting 0.2 s into the file: frames from (1 - 0.2) * 25 = 20 to
  // floor((1.99 - 0.2) * 25) = 44.
  const auto r = TimedToRanges(t.at("01_01"), 25, 0.2, 0, 100);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].first, 20);
  EXPECT_EQ(r[0].last, 44);
  // Clamped to the motion.
  EXPECT_EQ(TimedToRanges(t.at("01_01"), 25, 0.2, 0, 30)[0].last, 29);
}

TEST(Labels, TheSharedClipTableReads) {
  const auto path = testing::SharedData("mocap/cmu-labelled/labels.csv");
  UMBRA_REQUIRE_FILE(path);
  const auto t = ReadClipLabels(path);
  ASSERT_TRUE(t.count("06_11"));
  EXPECT_EQ(t.at("06_11").size(), 3u);
  // CC_Base files start at CMU frame 2: 240 -> (240 - 2) / 120 s.
  EXPECT_DOUBLE_EQ(t.at("06_11")[0].start_s, 238.0 / 120);
  EXPECT_DOUBLE_EQ(t.at("07_03")[0].start_s, 10.0 / 120);
}

}  // namespace
}  // namespace umbra::learn
