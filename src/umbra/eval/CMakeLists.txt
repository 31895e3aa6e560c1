# eval: joint errors of a motion against the truth, and how well poses explain the silhouettes.
umbra_add_module(eval SOURCES joint_error.cc silhouette_fit.cc held_out.cc head_orientation.cc
  DEPS umbra::io umbra::observe
  PRIVATE_DEPS ${OpenCV_LIBS})
umbra_add_test(umbra_eval_test SOURCES joint_error_test.cc silhouette_fit_test.cc
  silhouette_fit_badarg_test.cc held_out_test.cc
  held_out_badarg_test.cc head_orientation_test.cc
  DEPS umbra::eval umbra_testing_recording ${OpenCV_LIBS} GTest::gmock)
