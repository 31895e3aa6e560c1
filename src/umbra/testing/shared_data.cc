#include "umbra/testing/shared_data.h"

#include <unistd.h>

#include <cstdlib>

#include "umbra/util/error.h"

namespace umbra::testing {

std::filesystem::path SharedDir() {
  if (const char* env = std::getenv("UMBRA_SHARED_DIR")) return env;
  return std::filesystem::path(UMBRA_DEFAULT_SHARED_DIR);
}

std::filesystem::path SharedData(const std::string& relative) {
  return SharedDir() / "data" / relative;
}

std::filesystem::path SourceDir() {
  if (const char* env = std::getenv("UMBRA_SOURCE_DIR")) return env;
  return std::filesystem::path(UMBRA_DEFAULT_SOURCE_DIR);
}

std::filesystem::path ScratchDir(const std::string& name) {
  // Per process: ctest runs test cases in parallel processes, and several cases of one program
  // may share a name (e.g. a recording made once per process).
  auto dir = std::filesystem::temp_directory_path() /
             ("umbra_test_" + std::to_string(getpid()) + "_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::string InputErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError thrown";
  return "";
}

}  // namespace umbra::testing
