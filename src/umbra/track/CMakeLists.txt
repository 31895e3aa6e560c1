# track: a tracking run: the frame loop, the outputs written as it goes, checkpoints and resume.
umbra_add_module(track SOURCES tracker.cc scene_tracker.cc offline.cc motion_model_run.cc
  DEPS umbra::observe umbra::environment umbra::estimate umbra::io umbra::export
    umbra::initialize
  PRIVATE_DEPS umbra::learn TBB::tbb nlohmann_json::nlohmann_json ${OpenCV_LIBS})
umbra_add_test(umbra_track_test SOURCES tracker_test.cc tracker_motion_model_test.cc
  scene_tracker_test.cc offline_test.cc
  DEPS umbra::track umbra_testing_recording umbra::eval umbra::learn umbra::sim ${OpenCV_LIBS}
    GTest::gmock)
