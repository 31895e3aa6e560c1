// Test helpers: where the shared data (../shared) and the source tree are.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <string>

namespace umbra::testing {

// ../shared next to the checkout (or $UMBRA_SHARED_DIR).
std::filesystem::path SharedDir();
// $UMBRA_SHARED_DIR/data/<relative>.
std::filesystem::path SharedData(const std::string& relative);
// The umbra source tree (for tests reading committed artefacts).
std::filesystem::path SourceDir();
// A fresh, empty scratch directory, private to this test process.
std::filesystem::path ScratchDir(const std::string& name);
// The message of the umbra::InputError that `f` throws; "" and a test failure if it throws none
// (for *_badarg_test.cc files).
std::string InputErrorOf(const std::function<void()>& f);

}  // namespace umbra::testing

// Skips the current test when a shared file is missing (make demo must work without ../shared;
// CI always has it).
#define UMBRA_REQUIRE_FILE(path)                                              \
  do {                                                                        \
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << (path); \
  } while (0)
