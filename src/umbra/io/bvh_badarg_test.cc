// Malformed BVH files: each must fail with an umbra::InputError naming the file, the line and
// what was expected.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "umbra/io/bvh.h"
#include "umbra/testing/shared_data.h"
#include "umbra/util/error.h"

namespace umbra::io {
namespace {

using ::testing::HasSubstr;

// A valid file; the comments are its line numbers, which the cases below refer to.
const std::vector<std::string> kBase = {
    "HIERARCHY",                                                                 // 1
    "ROOT Hips",                                                                 // 2
    "{",                                                                         // 3
    "\tOFFSET 0 0 0",                                                            // 4
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation",  // 5
    "\tJOINT Spine",                                                             // 6
    "\t{",                                                                       // 7
    "\t\tOFFSET 0 1.5 0",                                                        // 8
    "\t\tCHANNELS 3 Zrotation Xrotation Yrotation",                              // 9
    "\t\tEnd Site",                                                              // 10
    "\t\t{",                                                                     // 11
    "\t\t\tOFFSET 0 2 0",                                                        // 12
    "\t\t}",                                                                     // 13
    "\t}",                                                                       // 14
    "}",                                                                         // 15
    "MOTION",                                                                    // 16
    "Frames: 3",                                                                 // 17
    "Frame Time: 0.04",                                                          // 18
    "1 2 3 10 20 30 -5 15 25",                                                   // 19
    "1.5 2 3 10 20 30 -5 15 25",                                                 // 20
    "2 2 3 10 20 30 -5 15 25",                                                   // 21
};

using Lines = std::vector<std::string>;

Lines With(int line, const std::string& text) {
  Lines l = kBase;
  l[line - 1] = text;
  return l;
}
Lines Without(int line) {
  Lines l = kBase;
  l.erase(l.begin() + (line - 1));
  return l;
}
Lines FirstLines(int count) { return Lines(kBase.begin(), kBase.begin() + count); }
Lines Appended(const std::string& text) {
  Lines l = kBase;
  l.push_back(text);
  return l;
}

struct BadCase {
  std::string name;
  Lines lines;
  int line;          // the line the message must name
  std::string what;  // a substring of what was expected/found
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

const BadCase kCases[] = {
    {"EmptyFile", {}, 1, "expected 'HIERARCHY'"},
    {"BinaryGarbage", {std::string("\x01\x02\xff\x00zz", 6)}, 1, "expected 'HIERARCHY'"},
    {"MisspelledHierarchy", With(1, "HIERARCH"), 1, "found 'HIERARCH'"},
    {"NoHierarchy", With(1, ""), 2,
     "expected 'HIERARCHY' at the start of a BVH file, found 'ROOT'"},
    {"NoRoot", With(2, "JOINT Hips"), 2, "expected 'ROOT' after HIERARCHY, found 'JOINT'"},
    {"MissingJointName", With(6, "\tJOINT   "), 6, "expected a joint name"},
    {"DuplicateJointName", With(6, "\tJOINT Hips"), 6,
     "duplicate joint name 'Hips' (first on line 2)"},
    {"MissingOpenBrace", Without(7), 7, "expected '{' to open joint 'Spine', found 'OFFSET'"},
    {"UnknownBlockKeyword", With(8, "\t\tOFSET 0 1.5 0"), 8, "found 'OFSET'"},
    {"NonNumericOffset", With(8, "\t\tOFFSET 0 x 0"), 8,
     "OFFSET component 2 of 3 of joint 'Spine'"},
    {"ShortOffset", With(8, "\t\tOFFSET 0 1.5"), 9, "expected a number (OFFSET component 3 of 3"},
    {"MissingOffset", Without(8), 13, "expected an OFFSET in joint 'Spine' before '}'"},
    {"UnknownChannelName", With(9, "\t\tCHANNELS 3 Zrotation Wrotation Yrotation"), 9,
     "channel 2 of 3 of joint 'Spine', found 'Wrotation'"},
    {"RepeatedChannel", With(9, "\t\tCHANNELS 3 Zrotation Xrotation Zrotation"), 9,
     "found 'Zrotation' twice"},
    {"ChannelCountTooLarge",
     With(5, "\tCHANNELS 7 Xposition Yposition Zposition Zrotation Yrotation Xrotation"), 5,
     "expected a channel count from 0 to 6 after CHANNELS in joint 'Hips', found '7'"},
    {"ChannelCountNegative", With(9, "\t\tCHANNELS -3 Zrotation Xrotation Yrotation"), 9,
     "channel count from 0 to 6"},
    {"ChannelCountNotANumber", With(9, "\t\tCHANNELS three Zrotation Xrotation Yrotation"), 9,
     "found 'three'"},
    {"ChannelCountAboveNames", With(9, "\t\tCHANNELS 4 Zrotation Xrotation Yrotation"), 10,
     "channel 4 of 4 of joint 'Spine', found 'End'"},
    {"ChannelCountBelowNames", With(9, "\t\tCHANNELS 2 Zrotation Xrotation Yrotation"), 9,
     "in joint 'Spine', found 'Yrotation'"},
    {"BadEndSite", With(10, "\t\tEnd Sight"), 10, "expected 'End Site', found 'End Sight'"},
    {"ChannelsInEndSite", With(12, "\t\t\tOFFSET 0 2 0 CHANNELS 1 Xrotation"), 12,
     "expected no CHANNELS in the End Site of 'Spine'"},
    {"MissingCloseBrace", Without(15), 15,
     "unbalanced braces: expected '}' closing joint 'Hips' (opened on line 3), found 'MOTION'"},
    {"ExtraCloseBrace", With(15, "}}"), 15, "unbalanced braces: '}' without a matching '{'"},
    {"HierarchyTruncated", FirstLines(9), 10,
     "expected '}' closing joint 'Spine' (opened on line 7), found end of file"},
    {"NoMotion", Without(16), 16,
     "expected 'ROOT' or 'MOTION' after the hierarchy, found 'Frames:'"},
    {"NoFramesLine", Without(17), 17, "expected 'Frames: <count>' after MOTION, found 'Frame'"},
    {"NegativeFrames", With(17, "Frames: -1"), 17, "expected a non-negative frame count"},
    {"NonNumericFrames", With(17, "Frames: many"), 17, "found 'many'"},
    {"MissingFrameCount", With(17, "Frames:"), 17,
     "non-negative frame count after 'Frames:', found nothing"},
    {"NoFrameTime", With(18, "Frame: 0.04"), 18, "expected 'Frame Time: <seconds>'"},
    {"ZeroFrameTime", With(18, "Frame Time: 0"), 18, "expected a positive frame time"},
    {"NegativeFrameTime", With(18, "Frame Time: -0.04"), 18, "found '-0.04'"},
    {"NonNumericFrameTime", With(18, "Frame Time: fast"), 18, "found 'fast'"},
    {"JunkAfterFrameTime", With(18, "Frame Time: 0.04 s"), 18,
     "end of the line after the frame time"},
    {"Truncated", Without(21), 21,
     "file truncated: expected 3 frame lines ('Frames:' on line 17), found 2"},
    {"TruncatedAfterHeader", FirstLines(18), 19,
     "expected 3 frame lines ('Frames:' on line 17), found 0"},
    {"FramesOverstated", With(17, "Frames: 5"), 22, "expected 5 frame lines"},
    {"TooFewValues", With(20, "1.5 2 3 10 20 30 -5 15"), 20,
     "expected 9 values (one per channel) in frame 2, found 8"},
    {"TooManyValues", With(19, "1 2 3 10 20 30 -5 15 25 0"), 19,
     "expected 9 values (one per channel) in frame 1, found 10"},
    {"NonNumericValue", With(20, "1.5 2 abc 10 20 30 -5 15 25"), 20,
     "expected a number for value 3 (joint 'Hips' Zposition) in frame 2, found 'abc'"},
    {"MalformedNumber", With(21, "2 2 3 10 20 30 -5 1.5.3 25"), 21,
     "joint 'Spine' Xrotation) in frame 3, found '1.5.3'"},
    {"NotFinite", With(21, "2 2 3 10 20 nan -5 15 25"), 21, "found 'nan'"},
    {"ExtraFrame", Appended("3 2 3 10 20 30 -5 15 25"), 22,
     "expected the end of the file after the 3 frames declared by 'Frames:' (line 17), found '3'"},
};

class BvhBadInput : public ::testing::TestWithParam<BadCase> {};

// Writes the case with the given line ending and checks the error.
void ExpectError(const BadCase& c, const std::string& eol) {
  // One directory per case and line ending: ctest may run the cases in parallel.
  const auto dir =
      umbra::testing::ScratchDir("bvh_badarg_" + c.name + (eol == "\n" ? "_lf" : "_crlf"));
  const auto path = dir / (c.name + ".bvh");
  {
    std::ofstream out(path, std::ios::binary);
    for (const std::string& l : c.lines) out << l << eol;
  }
  const std::string where = "line " + std::to_string(c.line);
  try {
    ReadBvh(path);
    ADD_FAILURE() << "no InputError for " << c.name;
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path.string() + ", " + where + ": ")) << e.what();
    EXPECT_THAT(e.what(), HasSubstr(c.what)) << e.what();
    EXPECT_EQ(e.source(), path.string());
    EXPECT_EQ(e.where(), where);
  }
}

TEST_P(BvhBadInput, ThrowsInputErrorWithFileAndLine) { ExpectError(GetParam(), "\n"); }
// Line numbers must not double-count CRLF line ends.
TEST_P(BvhBadInput, SameLineWithCrlf) { ExpectError(GetParam(), "\r\n"); }

INSTANTIATE_TEST_SUITE_P(Cases, BvhBadInput, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<BadCase>& info) {
                           return info.param.name;
                         });

TEST(BvhBadInputFiles, BaseFileIsValid) {
  std::string text;
  for (const std::string& l : kBase) text += l + "\n";
  const BvhMotion m = ParseBvh(text, "base");
  EXPECT_EQ(m.FrameCount(), 3);
  EXPECT_EQ(m.ChannelCount(), 9);
}

TEST(BvhBadInputFiles, MissingFile) {
  const auto path = umbra::testing::ScratchDir("bvh_missing") / "missing.bvh";
  try {
    ReadBvh(path);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path.string()));
    EXPECT_THAT(e.what(), HasSubstr("BVH file not found"));
  }
}

TEST(BvhBadInputFiles, DirectoryInsteadOfFile) {
  const auto dir = umbra::testing::ScratchDir("bvh_dir");
  try {
    ReadBvh(dir);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(dir.string()));
    EXPECT_THAT(e.what(), HasSubstr("expected a BVH file"));
  }
}

}  // namespace
}  // namespace umbra::io
