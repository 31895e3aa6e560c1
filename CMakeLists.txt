cmake_minimum_required(VERSION 3.25)
project(umbra VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(UMBRA_SANITIZE "Build with ASan and UBSan" OFF)
option(UMBRA_BUILD_TESTS "Build the unit tests" ON)
option(UMBRA_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(UMBRA_FUZZ "Build the libFuzzer targets of fuzz/ (clang; the fuzz preset)" OFF)
# Unity builds compile each module's sources in batches, one compiler run per batch: the headers
# (Eigen, OpenCV, gtest) are parsed and their templates compiled once per batch, not per file.
# The asan and fuzz presets, built from scratch in CI, use it. File-local names (anonymous
# namespaces) must therefore differ between the sources of one target; each test file that
# has helpers of a common name (Small(), Recording()) keeps them in a namespace of its own.
option(UMBRA_UNITY_BUILD "Compile each target's sources in batches (unity build)" OFF)
if(UMBRA_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()

# A compiler cache, when the machine has one, makes rebuilds after branch switches cheap.
find_program(UMBRA_CCACHE ccache)
if(UMBRA_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${UMBRA_CCACHE})
endif()

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# -O2 rather than -O3: the same speed on the hot loops here, and shorter builds on 2 cores.
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
add_compile_options(-Wall -Wextra -Wno-unused-parameter)
if(UMBRA_SANITIZE)
  # A finding stops the program (UBSan would otherwise print and go on, and the test pass). -O1:
  # the suite runs several times faster than at -O0 and the reports keep their lines (-g1).
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -O1 -g1)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
  # Under ASan, Eigen's headers switch to their own aligned allocator, while Debian's static
  # Ceres, built without ASan, keeps glibc's malloc: one inline allocator from each, chosen by
  # the linker, freed a block the other had allocated. One allocator for all (glibc's, which
  # ASan's malloc matches: 16-byte aligned; Eigen's debug assertions check that).
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
if(UMBRA_FUZZ)
  # Every library instrumented for coverage-guided fuzzing, with ASan and UBSan.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)  # as for UMBRA_SANITIZE
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d video)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(Ceres REQUIRED)

# Where tests and benchmarks find the shared data (../shared next to the checkout).
get_filename_component(UMBRA_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" ABSOLUTE)

include(cmake/UmbraHelpers.cmake)

if(UMBRA_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

add_subdirectory(src/umbra)
add_subdirectory(apps/umbra)
if(UMBRA_FUZZ)
  add_subdirectory(fuzz)
endif()
if(UMBRA_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
