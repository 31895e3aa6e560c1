# io module

# --- bvh ---
umbra_add_module(io SOURCES bvh.cc DEPS umbra::util Eigen3::Eigen)
umbra_add_test(umbra_io_test SOURCES bvh_test.cc bvh_badarg_test.cc DEPS umbra::io GTest::gmock)
# --- end bvh ---

# --- motion files, joint tracks, retargeting ---
target_sources(umbra_io PRIVATE joint_track.cc motion_file.cc retarget.cc)
target_link_libraries(umbra_io PUBLIC umbra::body Ceres::ceres nlohmann_json::nlohmann_json)
if(TARGET umbra_io_test)
  target_sources(umbra_io_test PRIVATE joint_track_test.cc motion_file_test.cc retarget_test.cc
    io_badarg_test.cc)
endif()

# --- capture directories (capture.toml, frame sources) ---
target_sources(umbra_io PRIVATE capture.cc)
target_link_libraries(umbra_io PUBLIC umbra::camera tomlplusplus::tomlplusplus)
if(TARGET umbra_io_test)
  target_sources(umbra_io_test PRIVATE capture_test.cc capture_badarg_test.cc)
endif()
# --- end capture ---
