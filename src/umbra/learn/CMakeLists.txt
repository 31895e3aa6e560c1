# learn: self-trained motion models and activity recognition (thesis chapter 6): motion
# snippets, spatio-temporal neighbourhood graphs with an exact spatial index, activity labels,
# recognition with HMM smoothing, label metrics, labelled sequences.
find_package(nanoflann REQUIRED)
umbra_add_module(learn
  SOURCES snippet.cc snippet_index.cc motion_graph.cc labels.cc activity.cc label_metrics.cc
    sequence.cc training.cc prediction.cc
  DEPS umbra::io umbra::body umbra::util nlohmann_json::nlohmann_json opencv_core
  PRIVATE_DEPS umbra::sim TBB::tbb nanoflann::nanoflann ${OpenCV_LIBS})
umbra_add_test(umbra_learn_test
  SOURCES snippet_test.cc snippet_index_test.cc motion_graph_test.cc labels_test.cc
    activity_test.cc label_metrics_test.cc sequence_test.cc prediction_test.cc
    learn_badarg_test.cc
  DEPS umbra::learn umbra::sim GTest::gmock)
