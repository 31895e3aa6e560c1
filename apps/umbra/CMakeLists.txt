add_executable(umbra main.cc cmd_model.cc cmd_import_bvh.cc cmd_export.cc cmd_eval.cc)
target_link_libraries(umbra PRIVATE umbra::io umbra::body umbra::eval CLI11::CLI11 spdlog::spdlog
  nlohmann_json::nlohmann_json)
