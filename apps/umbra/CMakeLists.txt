add_executable(umbra main.cc cmd_model.cc cmd_import_bvh.cc cmd_export.cc cmd_eval.cc
  cmd_simulate.cc cmd_track.cc cmd_experiment.cc)
target_link_libraries(umbra PRIVATE umbra::io umbra::body umbra::eval umbra::sim umbra::track
  umbra::experiment CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json)
