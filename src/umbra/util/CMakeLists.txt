umbra_add_module(util SOURCES error.cc progress.cc toml_file.cc atomic_file.cc output_path.cc
  DEPS tomlplusplus::tomlplusplus)
umbra_add_test(umbra_util_test SOURCES output_path_test.cc atomic_file_test.cc DEPS umbra::util)
