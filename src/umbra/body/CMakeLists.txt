umbra_add_module(body
  SOURCES skeleton.cc pose.cc body_model.cc kinematics.cc surface.cc
  DEPS umbra::math umbra::util)
umbra_add_test(umbra_body_test
  SOURCES skeleton_test.cc pose_test.cc kinematics_test.cc
  DEPS umbra::body GTest::gmock)
