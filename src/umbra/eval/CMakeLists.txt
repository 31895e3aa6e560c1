umbra_add_module(eval SOURCES joint_error.cc silhouette_fit.cc
  DEPS umbra::io umbra::observe umbra::track ${OpenCV_LIBS})
umbra_add_test(umbra_eval_test SOURCES joint_error_test.cc silhouette_fit_test.cc
  silhouette_fit_badarg_test.cc
  DEPS umbra::eval umbra_testing_recording GTest::gmock)
