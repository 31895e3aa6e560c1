umbra_add_module(observe SOURCES silhouette_error.cc
  DEPS umbra::render umbra::estimate umbra::camera umbra::body)
umbra_add_test(umbra_observe_test SOURCES silhouette_error_test.cc
  DEPS umbra::observe GTest::gmock)
