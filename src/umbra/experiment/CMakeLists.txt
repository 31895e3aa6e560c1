umbra_add_module(experiment SOURCES experiment.cc activities.cc motion_model.cc
  DEPS umbra::sim umbra::track umbra::eval umbra::learn
  PRIVATE_DEPS ${OpenCV_LIBS})
