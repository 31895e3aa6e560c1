# io: files umbra reads and writes: BVH, joint CSV, motion and shape files, retargeting of motion
# capture onto umbra's body, capture directories (capture.toml and their frame sources, and
# their assembly from real recordings: capture_builder.h) and the run files of a tracking run.
umbra_add_module(io
  SOURCES bvh.cc joint_track.cc motion_file.cc retarget.cc load_motion.cc capture.cc run_files.cc
    trc.cc capture_builder.cc capture_digest.cc
  DEPS umbra::util umbra::body umbra::camera Eigen3::Eigen opencv_core nlohmann_json::nlohmann_json
  PRIVATE_DEPS Ceres::ceres tomlplusplus::tomlplusplus ${OpenCV_LIBS})
umbra_add_test(umbra_io_test
  SOURCES bvh_test.cc bvh_badarg_test.cc joint_track_test.cc motion_file_test.cc retarget_test.cc
    io_badarg_test.cc capture_test.cc capture_badarg_test.cc run_files_test.cc load_motion_test.cc
    trc_test.cc retarget_cc_test.cc
    capture_builder_test.cc capture_builder_badarg_test.cc capture_digest_test.cc
  DEPS umbra::io ${OpenCV_LIBS} GTest::gmock)
