# observe: the observation model (thesis 4.3): the observed foreground of a capture
# (ForegroundSource; SegmentCapture writes it out for `umbra segment`), the shape error of a
# pose against it (SilhouetteError, an Evaluator) and the colour appearance term (thesis 5.1).
umbra_add_module(observe SOURCES silhouette_error.cc foreground.cc segment_capture.cc
  appearance.cc colour_shape_error.cc pyramid.cc
  DEPS umbra::evaluator umbra::render umbra::camera umbra::body umbra::image umbra::io
  PRIVATE_DEPS ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
umbra_add_test(umbra_observe_test SOURCES silhouette_error_test.cc appearance_test.cc pyramid_test.cc
  DEPS umbra::observe umbra::sim umbra_testing ${OpenCV_LIBS} GTest::gmock)
# Segmentation of simulated realistic captures against their true silhouettes.
umbra_add_test(umbra_observe_segment_test SOURCES foreground_test.cc segment_capture_badarg_test.cc
  DEPS umbra::observe umbra_testing_recording ${OpenCV_LIBS} GTest::gmock)
