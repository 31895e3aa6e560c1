# initialize: automatic initialisation of a capture's subject: shape and first pose from the
# silhouettes (visual hull footprint, key poses, the estimators, a shape-space fit).
umbra_add_module(initialize SOURCES key_poses.cc visual_hull.cc initializer.cc
  DEPS umbra::observe umbra::estimate umbra::io umbra::body
  PRIVATE_DEPS TBB::tbb ${OpenCV_LIBS})
umbra_add_test(umbra_initialize_test SOURCES key_poses_test.cc visual_hull_test.cc
  initializer_test.cc initialize_badarg_test.cc
  DEPS umbra::initialize umbra_testing_recording umbra::eval ${OpenCV_LIBS} GTest::gmock)
