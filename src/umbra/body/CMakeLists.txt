umbra_add_module(body
  SOURCES skeleton.cc pose.cc body_model.cc kinematics.cc surface.cc smoothing.cc shape_space.cc
    model_summary.cc pose_builder.cc
  DEPS umbra::math umbra::util nlohmann_json::nlohmann_json)
umbra_add_test(umbra_body_test
  SOURCES skeleton_test.cc pose_test.cc kinematics_test.cc smoothing_test.cc shape_space_test.cc
    surface_test.cc surface_render_test.cc
  DEPS umbra::body GTest::gmock ${OpenCV_LIBS})
