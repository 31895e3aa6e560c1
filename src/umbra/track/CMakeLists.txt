umbra_add_module(track SOURCES foreground.cc tracker.cc
  DEPS umbra::observe umbra::estimate umbra::io TBB::tbb nlohmann_json::nlohmann_json)
umbra_add_test(umbra_track_test SOURCES tracker_test.cc
  DEPS umbra::track umbra_testing_recording umbra::eval GTest::gmock)
