umbra_add_module(eval SOURCES joint_error.cc DEPS umbra::io ${OpenCV_LIBS})
umbra_add_test(umbra_eval_test SOURCES joint_error_test.cc DEPS umbra::eval GTest::gmock)
