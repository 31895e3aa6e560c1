# The command line's bad-input suite: every case of cases.txt is a ctest test that runs umbra
# and checks exit code 2, the message and that no input changed (run_case.cmake). The inputs
# are made by umbra itself in a fixture step (make_fixtures.cmake), so no shared data is needed.
set(UMBRA_BADARG_FIX ${CMAKE_CURRENT_BINARY_DIR}/fixtures)
set(UMBRA_BADARG_TABLE ${CMAKE_CURRENT_SOURCE_DIR}/cases.txt)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${UMBRA_BADARG_TABLE})

add_test(NAME UmbraCliBadInput.Fixtures
  COMMAND ${CMAKE_COMMAND} -DUMBRA=$<TARGET_FILE:umbra> -DFIX=${UMBRA_BADARG_FIX}
    -DSRC=${CMAKE_CURRENT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/make_fixtures.cmake)
set_tests_properties(UmbraCliBadInput.Fixtures PROPERTIES FIXTURES_SETUP umbra_badarg_inputs)

file(STRINGS ${UMBRA_BADARG_TABLE} lines ENCODING UTF-8)
set(count 0)
foreach(line IN LISTS lines)
  if(line MATCHES "^#" OR NOT line MATCHES " \\| ")
    continue()
  endif()
  string(FIND "${line}" " | " bar)
  string(SUBSTRING "${line}" 0 ${bar} name)
  string(STRIP "${name}" name)
  add_test(NAME UmbraCliBadInput.${name}
    COMMAND ${CMAKE_COMMAND} -DUMBRA=$<TARGET_FILE:umbra> -DTABLE=${UMBRA_BADARG_TABLE}
      -DCASE=${name} -DFIX=${UMBRA_BADARG_FIX} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/out/${name}
      -DSRC=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_case.cmake)
  set_tests_properties(UmbraCliBadInput.${name} PROPERTIES
    FIXTURES_REQUIRED umbra_badarg_inputs TIMEOUT 180)
  math(EXPR count "${count} + 1")
endforeach()
message(STATUS "umbra bad-input suite: ${count} cases")

# Every command accepts --quiet and --json (its help lists them), and --help exits 0.
foreach(command "model info" "model learn-shape" import-bvh export export-bvh joints smooth eval
    simulate track experiment "experiment activities" "experiment motion-model" overlay
    "capture new" "calibrate intrinsics" "calibrate extrinsics" "calibrate check" segment init
    "graph build" "graph grow" "graph info" recognize eval-labels sequence)
  separate_arguments(words UNIX_COMMAND "${command}")
  string(REPLACE " " "-" id "${command}")
  foreach(flag quiet json)
    add_test(NAME UmbraCli.Help.${id}.${flag} COMMAND umbra ${words} --help)
    set_tests_properties(UmbraCli.Help.${id}.${flag} PROPERTIES
      PASS_REGULAR_EXPRESSION "\n  (-q,)?--${flag} ")
  endforeach()
  add_test(NAME UmbraCli.Help.${id}.ExitsZero COMMAND umbra ${words} --help)
endforeach()
add_test(NAME UmbraCli.HelpExitsZero COMMAND umbra --help)
add_test(NAME UmbraCli.VersionExitsZero COMMAND umbra --version)
