umbra_add_module(render SOURCES silhouette.cc
  DEPS umbra::body umbra::camera umbra::image)
umbra_add_test(umbra_render_test SOURCES silhouette_test.cc
  DEPS umbra::render ${OpenCV_LIBS} GTest::gmock)
