# camera: pinhole + OpenCV distortion cameras, rigs, calibration file formats, checkerboard
# calibration and the turning of a calibration's world into umbra's.
umbra_add_module(camera
  SOURCES camera.cc rig.cc calibration_io.cc board.cc board_calibration.cc rig_alignment.cc
  DEPS umbra::util Eigen3::Eigen opencv_core
  PRIVATE_DEPS ${OpenCV_LIBS} tomlplusplus::tomlplusplus)

umbra_add_test(umbra_camera_test
  SOURCES camera_test.cc calibration_io_test.cc calibration_io_badarg_test.cc board_test.cc
    board_calibration_test.cc rig_alignment_test.cc rig_alignment_badarg_test.cc
  DEPS umbra::camera umbra_testing_boards ${OpenCV_LIBS} GTest::gmock)

# ProjectMany is the tracking hot path. At -O2 GCC only vectorises loops needing no scalar
# epilogue ("very cheap" cost model); the dynamic model lets it vectorise that loop (~3x faster).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(camera.cc PROPERTIES COMPILE_OPTIONS "-fvect-cost-model=dynamic")
endif()

# ProjectMany is on the hot path (every particle projects ~1000 vertices per camera); -O3 lets
# GCC vectorise it.
set_source_files_properties(camera.cc PROPERTIES COMPILE_OPTIONS "-O3")
