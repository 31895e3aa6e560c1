#include "umbra/util/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <fstream>
#include <string>
#include <vector>

#include "umbra/util/error.h"

namespace umbra {
namespace {
namespace fs = std::filesystem;

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("umbra_atomic_file_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ignored;
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add, ignored);
    fs::remove_all(dir_, ignored);
  }
  // The names in the test folder, to see that no temporary file is left behind.
  std::vector<std::string> Names() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename());
    std::sort(names.begin(), names.end());
    return names;
  }
  fs::path dir_;
};

TEST_F(AtomicFileTest, WritesANewFileAndReplacesAnOldOne) {
  const fs::path target = dir_ / "results.csv";
  WriteFileAtomically(target, "old\n");
  EXPECT_EQ(ReadWholeFile(target), "old\n");
  const std::string bytes("new\0with a zero byte and no newline", 35);
  WriteFileAtomically(target, bytes);
  EXPECT_EQ(ReadWholeFile(target), bytes);
  EXPECT_EQ(Names(), std::vector<std::string>{"results.csv"});
  WriteFileAtomically(target, "");
  EXPECT_EQ(fs::file_size(target), 0u);
}

TEST_F(AtomicFileTest, ReadOnlyFolderKeepsTheOldContent) {
  if (::geteuid() == 0) GTEST_SKIP() << "root ignores folder permissions";
  const fs::path target = dir_ / "run.json";
  WriteFileAtomically(target, "old\n");
  fs::permissions(dir_, fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write,
                  fs::perm_options::remove);
  EXPECT_THROW(WriteFileAtomically(target, "new\n"), InputError);
  fs::permissions(dir_, fs::perms::owner_write, fs::perm_options::add);
  EXPECT_EQ(ReadWholeFile(target), "old\n");
  EXPECT_EQ(Names(), std::vector<std::string>{"run.json"});
}

TEST_F(AtomicFileTest, TargetThatIsAFolderIsLeftAsItIs) {
  const fs::path target = dir_ / "plots";
  fs::create_directories(target);
  WriteFileAtomically(target / "inside.txt", "kept\n");
  try {
    WriteFileAtomically(target, "a file over a folder\n");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), target.string());
  }
  EXPECT_TRUE(fs::is_directory(target));
  EXPECT_EQ(ReadWholeFile(target / "inside.txt"), "kept\n");
  EXPECT_EQ(Names(), std::vector<std::string>{"plots"});
}

// A full disk, also for root: a file size limit makes the write of the temporary file fail
// part-way (EFBIG) as a full disk would (ENOSPC).
TEST_F(AtomicFileTest, FailedWriteKeepsTheOldContent) {
  const fs::path target = dir_ / "joints.bvh";
  WriteFileAtomically(target, "old\n");
  rlimit old_limit{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old_limit), 0);
  rlimit small = old_limit;
  small.rlim_cur = 4096;
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);  // EFBIG instead of a signal
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  bool threw = false;
  try {
    WriteFileAtomically(target, std::string(1 << 20, 'x'));
  } catch (const InputError&) {
    threw = true;
  }
  ::setrlimit(RLIMIT_FSIZE, &old_limit);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_TRUE(threw);
  EXPECT_EQ(ReadWholeFile(target), "old\n");
  EXPECT_EQ(Names(), std::vector<std::string>{"joints.bvh"});
}

TEST_F(AtomicFileTest, MissingFolderIsAnInputErrorNamingThePath) {
  const fs::path target = dir_ / "no_such_folder" / "a.txt";
  try {
    WriteFileAtomically(target, "x");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), target.string());
  }
  EXPECT_TRUE(Names().empty());
}

}  // namespace
}  // namespace umbra
