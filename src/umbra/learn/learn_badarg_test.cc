// Bad motion graph and label files are refused with messages naming the file, where and what
// was expected.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "umbra/learn/labels.h"
#include "umbra/learn/motion_graph.h"
#include "umbra/sim/builtin_motion.h"
#include "umbra/testing/shared_data.h"

namespace umbra::learn {
namespace {

using ::testing::HasSubstr;
using testing::InputErrorOf;
namespace fs = std::filesystem;

std::string Bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
void Write(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
}

class GraphFileBadArg : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::ScratchDir("graph_badarg");
    MotionGraph g;
    AddMotion(g, sim::MakeBuiltinMotion("wave", body::Shape::MeanMale()), "wave");
    g.Save(dir_ / "good.umg");
    good_ = Bytes(dir_ / "good.umg");
  }
  std::string LoadError(const std::string& bytes) {
    Write(dir_ / "bad.umg", bytes);
    return InputErrorOf([&] { MotionGraph::Load(dir_ / "bad.umg"); });
  }
  fs::path dir_;
  std::string good_;
};

TEST_F(GraphFileBadArg, Missing) {
  EXPECT_THAT(InputErrorOf([&] { MotionGraph::Load(dir_ / "nope.umg"); }),
              HasSubstr("cannot open"));
}

TEST_F(GraphFileBadArg, WrongMagic) {
  EXPECT_THAT(LoadError("{\"vertices\": 3}"), HasSubstr("not an umbra motion graph"));
}

TEST_F(GraphFileBadArg, WrongVersion) {
  std::string b = good_;
  b[8] = 9;
  EXPECT_THAT(LoadError(b), HasSubstr("motion graph version 9"));
}

TEST_F(GraphFileBadArg, Truncated) {
  EXPECT_THAT(LoadError(good_.substr(0, good_.size() - 100)), HasSubstr("truncated"));
  EXPECT_THAT(LoadError(good_.substr(0, 30)), HasSubstr("truncated"));
}

TEST_F(GraphFileBadArg, TrailingBytes) {
  EXPECT_THAT(LoadError(good_ + "xyz"), HasSubstr("end marker"));
}

TEST_F(GraphFileBadArg, HeaderKeys) {
  std::string b = good_;
  const size_t at = b.find("\"eps_tn\"");
  ASSERT_NE(at, std::string::npos);
  b.replace(at, 8, "\"eps_tX\"");
  EXPECT_THAT(LoadError(b), HasSubstr("header key eps_tn"));
  b = good_;
  const size_t set = b.find("\"tracking\"");
  b.replace(set, 10, "\"trackinX\"");
  EXPECT_THAT(LoadError(b), HasSubstr("unknown parameter set trackinX"));
}

TEST_F(GraphFileBadArg, EdgeToAMissingVertex) {
  // The first successor edge sits right after the snippet block: make its target huge.
  MotionGraph g = MotionGraph::Load(dir_ / "good.umg");
  std::uint64_t header_bytes = 0;  // at byte 12: not aligned for a uint64_t, so copied out
  std::memcpy(&header_bytes, good_.data() + 12, sizeof header_bytes);
  const size_t header_end = 8 + 4 + 8 + header_bytes;
  const size_t edges =
      header_end + size_t(g.size()) * (12 + 8 * g.set().size() + 4 * size_t(g.snippet_size()));
  std::string b = good_;
  const std::int32_t huge = 1 << 30;
  std::memcpy(&b[edges + 4], &huge, 4);
  EXPECT_THAT(LoadError(b), HasSubstr("to a missing vertex"));
}

TEST(LabelFileBadArg, RangeFiles) {
  const auto dir = testing::ScratchDir("labels_badarg");
  auto error = [&](const std::string& text) {
    Write(dir / "l.csv", text);
    return InputErrorOf([&] { ReadLabelRanges(dir / "l.csv"); });
  };
  EXPECT_THAT(error(""), HasSubstr("empty labels file"));
  EXPECT_THAT(error("a,b,c\n"), HasSubstr("expected the header track,label,first_frame"));
  EXPECT_THAT(error("label,first_frame,last_frame\nwalk,3\n"),
              HasSubstr("line 2: expected 3 columns, got 2"));
  EXPECT_THAT(error("label,first_frame,last_frame\nwalk,x,4\n"),
              HasSubstr("expected an integer first_frame, got 'x'"));
  EXPECT_THAT(error("label,first_frame,last_frame\nwalk,5,4\n"),
              HasSubstr("last_frame 4 before first_frame 5"));
  EXPECT_THAT(error("label,first_frame,last_frame\n,1,4\n"), HasSubstr("expected a label name"));
  EXPECT_THAT(InputErrorOf([&] { ReadLabelRanges(dir / "none.csv"); }), HasSubstr("cannot open"));
}

TEST(LabelFileBadArg, FrameFiles) {
  const auto dir = testing::ScratchDir("frame_labels_badarg");
  auto error = [&](const std::string& text) {
    Write(dir / "l.csv", text);
    return InputErrorOf([&] { ReadFrameLabels(dir / "l.csv"); });
  };
  EXPECT_THAT(error("time,trunk\n"), HasSubstr("expected the header frame,<track>"));
  EXPECT_THAT(error("frame,trunk,trunk\n"), HasSubstr("appears twice"));
  EXPECT_THAT(error("frame,trunk\n3,walk\n2,walk\n"), HasSubstr("line 3: frame 2 after frame 3"));
  EXPECT_THAT(error("frame,trunk\n3\n"), HasSubstr("line 2: expected 2 columns"));
  Write(dir / "l.csv", "x,y\n");
  EXPECT_THAT(InputErrorOf([&] { ReadAnyLabels(dir / "l.csv"); }),
              HasSubstr("expected a frame labels header"));
}

TEST(LabelFileBadArg, ClipTables) {
  const auto dir = testing::ScratchDir("clip_labels_badarg");
  Write(dir / "labels.csv", "clip,label,first\n");
  EXPECT_THAT(InputErrorOf([&] { ReadClipLabels(dir / "labels.csv"); }),
              HasSubstr("expected the header clip,label,first_frame_120fps"));
  Write(dir / "labels.csv", "clip,label,first_frame_120fps,last_frame_120fps\n01_01,walk,5,x\n");
  EXPECT_THAT(InputErrorOf([&] { ReadClipLabels(dir / "labels.csv"); }),
              HasSubstr("line 2: expected an integer last_frame_120fps"));
  Write(dir / "labels.csv", "clip,label,first_frame_120fps,last_frame_120fps\n01_01,walk,5,9\n");
  Write(dir / "manifest.csv", "clip,fps\n01_01,60\n");
  EXPECT_THAT(InputErrorOf([&] { ReadClipLabels(dir / "labels.csv"); }),
              HasSubstr("manifest.csv, line 1: expected the columns clip and"));
}

}  // namespace
}  // namespace umbra::learn
