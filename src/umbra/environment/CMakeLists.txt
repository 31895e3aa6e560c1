# environment: layered environment models (thesis 5.2): blocking layers from polygons and
# occluder boxes, the human appearance mask, Eq. 5.5-5.9, people as occluders of each other.
umbra_add_module(environment SOURCES layers.cc
  DEPS umbra::image umbra::camera umbra::io opencv_core
  PRIVATE_DEPS ${OpenCV_LIBS})
umbra_add_test(umbra_environment_test SOURCES layers_test.cc layers_badarg_test.cc
  DEPS umbra::environment umbra::observe umbra::sim ${OpenCV_LIBS} GTest::gmock)
