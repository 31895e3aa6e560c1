// Activity label files (docs/activities.md).
//
//  * range files, the labels of a training sequence: CSV with the header
//      track,label,first_frame,last_frame
//    (the track column may be left out: the track is then "activity"), one row per labelled
//    range of motion-file frames, inclusive. Several tracks (left_hand, right_hand, trunk, ...)
//    label the same frames independently; where ranges of one track overlap, the later row wins.
//  * frame files, what recognition writes: CSV with the header frame,<track>[,<track>...] and
//    one row per frame; "unknown" where nothing matched, empty where a truth is unlabelled.
//  * clip tables, the labels of a folder of BVH clips (the CMU annotation of cmu-labelled/):
//      clip,label,first_frame_120fps,last_frame_120fps
//    with frames in CMU's 120 fps numbering; an optional manifest.csv beside it gives each
//    clip's file_frame_offset_120fps (0 when absent).
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace umbra::learn {

inline constexpr char kUnknownLabel[] = "unknown";
inline constexpr char kDefaultTrack[] = "activity";

struct LabelRange {
  std::string track = kDefaultTrack;
  std::string label;
  int first = 0, last = 0;  // inclusive
};

// Per-frame labels of one sequence.
struct FrameLabels {
  std::vector<std::string> tracks;
  std::vector<int> frames;                       // ascending frame numbers
  std::vector<std::vector<std::string>> labels;  // [track][row]; "" = not labelled

  int num_frames() const { return static_cast<int>(frames.size()); }
  int FindTrack(const std::string& name) const;  // -1 when absent
  // The label of `frame` in `track`, "" when the frame is absent.
  std::string At(int track, int frame) const;
};

// Range files. Throws InputError naming the file, the line and what was expected.
std::vector<LabelRange> ReadLabelRanges(const std::filesystem::path& path);
void WriteLabelRanges(const std::filesystem::path& path, const std::vector<LabelRange>& ranges);
// Per-frame labels of frames [first_frame, first_frame + count) from ranges (tracks in order of
// first appearance).
FrameLabels RangesToFrames(const std::vector<LabelRange>& ranges, int first_frame, int count);
// Maximal runs of equal labels (unlabelled frames and "unknown" skipped).
std::vector<LabelRange> FramesToRanges(const FrameLabels& labels);

// Frame files.
FrameLabels ReadFrameLabels(const std::filesystem::path& path);
void WriteFrameLabels(const std::filesystem::path& path, const FrameLabels& labels);

// Either kind, told apart by the header (range files expand over the frames they cover).
FrameLabels ReadAnyLabels(const std::filesystem::path& path);

// Clip tables: per clip, labelled ranges in seconds of the clip's file (first frame at 0 s).
struct TimedLabel {
  std::string track = kDefaultTrack;
  std::string label;
  double start_s = 0, end_s = 0;  // inclusive
};
std::map<std::string, std::vector<TimedLabel>> ReadClipLabels(const std::filesystem::path& path);

// Ranges of motion frames for timed labels of a clip whose motion frame k lies at
// `start_s + k / fps` seconds of the clip's file.
std::vector<LabelRange> TimedToRanges(const std::vector<TimedLabel>& labels, double fps,
                                      double start_s, int first_frame, int count);

}  // namespace umbra::learn
