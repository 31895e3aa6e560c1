#include "umbra/util/output_path.h"

#include <gtest/gtest.h>

#include <fstream>

#include "umbra/util/error.h"

namespace umbra {
namespace {
namespace fs = std::filesystem;

class OutputPathTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        fs::temp_directory_path() /
        ("umbra_output_path_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
         "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "cap" / "groundtruth");
    std::ofstream(dir_ / "cap" / "capture.toml") << "version = 1\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(OutputPathTest, SameFileInAnySpelling) {
  const fs::path file = dir_ / "cap" / "capture.toml";
  EXPECT_TRUE(IsSameOrInside(file, file));
  EXPECT_TRUE(IsSameOrInside(dir_ / "cap" / "groundtruth" / ".." / "capture.toml", file));
  EXPECT_TRUE(IsSameOrInside(dir_ / "cap" / "." / "capture.toml", file));
}

TEST_F(OutputPathTest, InsideTheInputFolderAlsoWhenMissing) {
  const fs::path cap = dir_ / "cap";
  EXPECT_TRUE(IsSameOrInside(cap / "groundtruth", cap));
  EXPECT_TRUE(IsSameOrInside(cap / "new" / "deeper", cap));  // not there yet
  EXPECT_TRUE(IsSameOrInside(dir_ / "cap/", cap));
  EXPECT_TRUE(IsSameOrInside(cap, dir_ / "cap/"));
}

TEST_F(OutputPathTest, NeighboursAndParentsAreFine) {
  const fs::path cap = dir_ / "cap";
  EXPECT_FALSE(IsSameOrInside(dir_ / "cap2", cap));  // a common prefix of characters only
  EXPECT_FALSE(IsSameOrInside(dir_ / "run", cap));
  EXPECT_FALSE(IsSameOrInside(dir_, cap));  // a parent of the input is not inside it
  EXPECT_FALSE(IsSameOrInside(fs::path(), cap));
  EXPECT_FALSE(IsSameOrInside(cap, fs::path()));
}

TEST_F(OutputPathTest, SymbolicAndHardLinksAreSeenThrough) {
  const fs::path cap = dir_ / "cap";
  fs::create_directory_symlink(cap, dir_ / "link");
  EXPECT_TRUE(IsSameOrInside(dir_ / "link" / "groundtruth", cap));
  fs::create_hard_link(cap / "capture.toml", dir_ / "hard.toml");
  EXPECT_TRUE(IsSameOrInside(dir_ / "hard.toml", cap / "capture.toml"));
}

TEST_F(OutputPathTest, RelativeAndAbsoluteAgree) {
  const fs::path old = fs::current_path();
  fs::current_path(dir_);
  EXPECT_TRUE(IsSameOrInside("cap/groundtruth", dir_ / "cap"));
  EXPECT_TRUE(IsSameOrInside(dir_ / "cap" / "x", "cap"));
  EXPECT_FALSE(IsSameOrInside("elsewhere", "cap"));
  fs::current_path(old);
}

TEST_F(OutputPathTest, CheckNamesBothOptions) {
  try {
    CheckOutputNotInput("--out", dir_ / "cap" / "groundtruth", "CAPTURE", dir_ / "cap");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "--out");
    EXPECT_NE(std::string(e.what()).find("inside CAPTURE"), std::string::npos) << e.what();
  }
  try {
    CheckOutputNotInput("--out", dir_ / "cap" / "capture.toml", "FILE",
                        dir_ / "cap" / "capture.toml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("same path as FILE"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(CheckOutputNotInput("--out", dir_ / "run", "CAPTURE", dir_ / "cap"));
}

TEST_F(OutputPathTest, OutputFolderUnderAFileIsAnInputError) {
  EXPECT_NO_THROW(CreateOutputFolder("--out", dir_ / "run" / "deeper"));
  EXPECT_TRUE(fs::is_directory(dir_ / "run" / "deeper"));
  try {
    CreateOutputFolder("--out", dir_ / "cap" / "capture.toml" / "run");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "--out");
    EXPECT_NE(std::string(e.what()).find("cannot create the output folder"), std::string::npos);
  }
  EXPECT_THROW(CreateOutputFolder("--out", dir_ / "cap" / "capture.toml"), InputError);
}

}  // namespace
}  // namespace umbra
