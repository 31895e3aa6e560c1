// Bad input to the motion and joint files: each case names the file, the key or line, and
// what was expected.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "umbra/io/joint_track.h"
#include "umbra/io/motion_file.h"
#include "umbra/testing/shared_data.h"
#include "umbra/util/error.h"

namespace umbra::io::io_badarg_test {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

std::filesystem::path WriteText(const std::string& name, const std::string& text) {
  const auto path = testing::ScratchDir("io_badarg_" + name) / name;
  std::ofstream(path) << text;
  return path;
}

std::string ErrorOf(const std::function<void()>& f) { return testing::InputErrorOf(f); }

TEST(MotionFileBadArg, MissingFile) {
  EXPECT_THAT(ErrorOf([] { ReadMotion("/nonexistent/m.json"); }),
              AllOf(HasSubstr("/nonexistent/m.json"), HasSubstr("cannot open")));
}

TEST(MotionFileBadArg, NotJson) {
  const auto p = WriteText("a.json", "{ not json");
  EXPECT_THAT(ErrorOf([&] { ReadMotion(p); }), AllOf(HasSubstr("a.json"), HasSubstr("JSON")));
}

TEST(MotionFileBadArg, NumberBeyondDouble) {
  // Found by fuzzing: the JSON parser's number overflow escaped as an uncaught exception.
  const auto p = WriteText("huge.json", R"({"format":"umbra-motion","fps":-1808.9706992E49949})");
  EXPECT_THAT(ErrorOf([&] { ReadMotion(p); }),
              AllOf(HasSubstr("huge.json"), HasSubstr("not valid JSON"), HasSubstr("overflow")));
}

TEST(MotionFileBadArg, WrongFormatAndVersion) {
  const auto p = WriteText("b.json", R"({"format":"other","version":1})");
  EXPECT_THAT(ErrorOf([&] { ReadMotion(p); }), HasSubstr("key format"));
  const auto q = WriteText("c.json", R"({"format":"umbra-motion","version":9})");
  EXPECT_THAT(ErrorOf([&] { ReadMotion(q); }), HasSubstr("key version"));
}

TEST(MotionFileBadArg, UnknownSetAndBadFps) {
  const auto p = WriteText("d.json", R"({"format":"umbra-motion","version":1,
      "parameter_set":"huge","fps":25,"parameters":[],"frames":[]})");
  EXPECT_THAT(ErrorOf([&] { ReadMotion(p); }),
              AllOf(HasSubstr("parameter_set"), HasSubstr("huge")));
  const auto q = WriteText("e.json", R"({"format":"umbra-motion","version":1,
      "parameter_set":"upright","fps":-1,"parameters":[],"frames":[]})");
  EXPECT_THAT(ErrorOf([&] { ReadMotion(q); }), HasSubstr("key fps"));
}

TEST(MotionFileBadArg, FrameOfWrongLengthAndParameterNames) {
  const auto dir = testing::ScratchDir("io_badarg_frames");
  Motion m;
  m.set = &body::ParameterSet::Upright();
  m.poses.push_back(m.set->NullPose());
  WriteMotion(dir / "ok.json", m);
  std::ifstream in(dir / "ok.json");
  nlohmann::json j = nlohmann::json::parse(in);
  nlohmann::json truncated = j;
  truncated["frames"][0].erase(truncated["frames"][0].size() - 1);
  const auto p = WriteText("f.json", truncated.dump());
  EXPECT_THAT(ErrorOf([&] { ReadMotion(p); }),
              AllOf(HasSubstr("frames[0]"), HasSubstr("expected 38 numbers, found 37")));
  nlohmann::json renamed = j;
  renamed["parameters"][0] = "BEC.q";
  const auto q = WriteText("g.json", renamed.dump());
  EXPECT_THAT(ErrorOf([&] { ReadMotion(q); }), HasSubstr("parameters[0]"));
}

TEST(JointTrackBadArg, BadHeader) {
  const auto p = WriteText("h.csv", "frame,time,A_x,A_y,A_z\n0,0,1,2,3\n");
  EXPECT_THAT(ErrorOf([&] { ReadJointTrack(p); }),
              AllOf(HasSubstr("h.csv"), HasSubstr("line 1"), HasSubstr("frame,time_s")));
  const auto q = WriteText("i.csv", "frame,time_s,A_x,A_z,A_y\n");
  EXPECT_THAT(ErrorOf([&] { ReadJointTrack(q); }), HasSubstr("A_y,A_z"));
}

TEST(JointTrackBadArg, ShortRowAndNonNumber) {
  const auto p = WriteText("j.csv", "frame,time_s,A_x,A_y,A_z\n0,0,1,2,3\n1,0.04,1,2\n");
  EXPECT_THAT(ErrorOf([&] { ReadJointTrack(p); }),
              AllOf(HasSubstr("line 3"), HasSubstr("expected 5 values, found 4")));
  const auto q = WriteText("k.csv", "frame,time_s,A_x,A_y,A_z\n0,0,1,x2,3\n");
  EXPECT_THAT(ErrorOf([&] { ReadJointTrack(q); }),
              AllOf(HasSubstr("line 2"), HasSubstr("'x2'"), HasSubstr("expected a number")));
}

}  // namespace
}  // namespace umbra::io::io_badarg_test
