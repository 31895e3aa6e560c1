# libFuzzer targets for the readers of user files (configure with the `fuzz` preset: clang,
# -fsanitize=fuzzer plus ASan and UBSan). `make fuzz` builds and runs them.
set(UMBRA_FUZZ_TARGETS bvh strategy joint_csv motion capture_toml calibration shape)
foreach(name ${UMBRA_FUZZ_TARGETS})
  add_executable(fuzz_${name} fuzz_${name}.cc)
  target_link_libraries(fuzz_${name} PRIVATE umbra::io umbra::body umbra::camera umbra::estimate umbra::util)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
list(TRANSFORM UMBRA_FUZZ_TARGETS PREPEND fuzz_ OUTPUT_VARIABLE UMBRA_FUZZ_EXECUTABLES)
add_custom_target(fuzz_targets DEPENDS ${UMBRA_FUZZ_EXECUTABLES})
