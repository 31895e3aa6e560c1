if(UMBRA_BUILD_TESTS)
  add_library(umbra_testing STATIC shared_data.cc)
  target_include_directories(umbra_testing PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(umbra_testing PUBLIC GTest::gtest umbra::util)
  target_compile_definitions(umbra_testing PRIVATE
    UMBRA_DEFAULT_SHARED_DIR="${UMBRA_SHARED_DIR}" UMBRA_DEFAULT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Simulated captures for the tests of the modules after the studio (track, eval).
  add_library(umbra_testing_recording STATIC recording.cc)
  target_link_libraries(umbra_testing_recording PUBLIC umbra_testing umbra::sim)
endif()
