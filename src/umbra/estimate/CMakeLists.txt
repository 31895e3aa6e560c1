# estimate: particle sets, motion model, SIR / APF / PS / IHS / BIHS (thesis chapter 4).

# The schedule files of data/schedules are compiled in, so the program works without the data
# directory; the built-in text is the shipped file, byte for byte.
file(GLOB UMBRA_SCHEDULE_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/data/schedules/*.toml)
list(SORT UMBRA_SCHEDULE_FILES)
set(UMBRA_SCHEDULE_ENTRIES "")
foreach(schedule_file IN LISTS UMBRA_SCHEDULE_FILES)
  get_filename_component(schedule_name ${schedule_file} NAME)
  file(READ ${schedule_file} schedule_text)
  string(APPEND UMBRA_SCHEDULE_ENTRIES
    "    {\"${schedule_name}\", R\"umbra_toml(${schedule_text})umbra_toml\"},\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${schedule_file})
endforeach()
configure_file(builtin_schedules.cc.in ${CMAKE_CURRENT_BINARY_DIR}/builtin_schedules.cc @ONLY)
# It defines the table that strategy.cc declares: compiled on its own in unity builds.
set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/builtin_schedules.cc
  PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

umbra_add_module(estimate
  SOURCES weights.cc particle_set.cc motion_model.cc partitions.cc config_reader.cc sampler.cc
    polish.cc restarts.cc retry.cc mixture.cc prediction.cc strategy.cc estimator.cc local_search.cc
    ${CMAKE_CURRENT_BINARY_DIR}/builtin_schedules.cc
  DEPS umbra::evaluator umbra::body umbra::util
  PRIVATE_DEPS TBB::tbb tomlplusplus::tomlplusplus)

umbra_add_test(umbra_estimate_test
  SOURCES weights_test.cc local_search_test.cc motion_model_test.cc partitions_test.cc strategy_test.cc
    sections_test.cc sampler_test.cc estimator_test.cc estimate_badarg_test.cc coarse_test.cc
  DEPS umbra::estimate umbra_testing_doubles TBB::tbb GTest::gmock tomlplusplus::tomlplusplus)
