umbra_add_module(render SOURCES silhouette.cc triangle_index.cc
  DEPS umbra::body umbra::camera umbra::image)
umbra_add_test(umbra_render_test SOURCES silhouette_test.cc silhouette_badarg_test.cc triangle_index_test.cc
  DEPS umbra::render umbra_testing ${OpenCV_LIBS} GTest::gmock)
# The hot path: -O3 trims ~12 % of the instructions of the hull and scan loops (callgrind).
set_source_files_properties(silhouette.cc PROPERTIES COMPILE_OPTIONS "-O3")
