# testing: what the tests share, never linked into the program. It comes last in the module
# order: each piece uses only the modules it names.
if(UMBRA_BUILD_TESTS)
  # Where the shared data and the source tree are; scratch folders; InputError capture.
  add_library(umbra_testing STATIC shared_data.cc)
  target_include_directories(umbra_testing PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(umbra_testing PUBLIC GTest::gtest umbra::util)
  target_compile_definitions(umbra_testing PRIVATE
    UMBRA_DEFAULT_SHARED_DIR="${UMBRA_SHARED_DIR}" UMBRA_DEFAULT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Test doubles of an observation model with a known optimum (for the estimators' tests).
  add_library(umbra_testing_doubles STATIC synthetic_evaluator.cc)
  target_link_libraries(umbra_testing_doubles PUBLIC umbra::evaluator umbra::body umbra::math
    umbra::util)
  # Rendered checkerboard views through known cameras (the calibration tests).
  add_library(umbra_testing_boards STATIC board_images.cc)
  target_link_libraries(umbra_testing_boards PUBLIC umbra::camera ${OpenCV_LIBS})
  # Simulated captures for the tests of the modules after the studio (track, eval).
  add_library(umbra_testing_recording STATIC recording.cc)
  target_link_libraries(umbra_testing_recording PUBLIC umbra_testing umbra::sim)
endif()
