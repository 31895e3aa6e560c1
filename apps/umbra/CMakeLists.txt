add_executable(umbra main.cc cmd_model.cc cmd_import_bvh.cc cmd_export.cc cmd_eval.cc
  cmd_simulate.cc cmd_track.cc cmd_experiment.cc)
target_link_libraries(umbra PRIVATE umbra::io umbra::body umbra::eval umbra::sim umbra::track
  umbra::experiment CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json)

# Bad command-line values are refused with a message naming the option (no capture is read).
if(UMBRA_BUILD_TESTS)
  foreach(value -1 nan abc)
    add_test(NAME UmbraCliBadArg.TrackDetail_${value}
      COMMAND umbra track does-not-matter --out unused --detail ${value})
    set_tests_properties(UmbraCliBadArg.TrackDetail_${value} PROPERTIES
      PASS_REGULAR_EXPRESSION "--detail: expected a finite number >= 0, got '${value}'")
  endforeach()
  add_test(NAME UmbraCliBadArg.TrackThreads COMMAND umbra track x --out unused --threads -2)
  set_tests_properties(UmbraCliBadArg.TrackThreads PROPERTIES
    PASS_REGULAR_EXPRESSION "--threads: expected a finite number >= 0, got '-2'")
endif()
