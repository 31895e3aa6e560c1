add_executable(umbra main.cc cmd_model.cc cmd_import_bvh.cc cmd_export.cc cmd_eval.cc
  cmd_simulate.cc cmd_track.cc cmd_experiment.cc cmd_overlay.cc cmd_capture.cc cmd_calibrate.cc
  cmd_segment.cc cmd_init.cc cmd_graph.cc cmd_labels.cc cmd_experiment_learn.cc cmd_sequence.cc)
target_link_libraries(umbra PRIVATE umbra::io umbra::body umbra::eval umbra::sim umbra::track
  umbra::experiment umbra::export umbra::initialize umbra::learn CLI11::CLI11 spdlog::spdlog
  nlohmann_json::nlohmann_json)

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
    PASS_REGULAR_EXPRESSION "--threads: expected a whole number from 0 to 1024, got '-2'")
  # umbra eval: the joint errors need --truth and --estimate, the held-out check --motion,
  # --camera and --capture.
  add_test(NAME UmbraCliBadArg.EvalWithoutTruth COMMAND umbra eval)
  set_tests_properties(UmbraCliBadArg.EvalWithoutTruth PROPERTIES
    PASS_REGULAR_EXPRESSION "--truth: required \\(or --capture, --motion and --camera")
  add_test(NAME UmbraCliBadArg.EvalCameraWithoutMotion COMMAND umbra eval --camera cam4)
  set_tests_properties(UmbraCliBadArg.EvalCameraWithoutMotion PROPERTIES
    PASS_REGULAR_EXPRESSION "--motion: required with --camera")
  # umbra export: joint files hold no poses; unknown formats are refused.
  add_test(NAME UmbraCliBadArg.ExportCsvToBvh
    COMMAND umbra export joints.csv --format bvh --out x.bvh)
  set_tests_properties(UmbraCliBadArg.ExportCsvToBvh PROPERTIES
    PASS_REGULAR_EXPRESSION "joints.csv: a joint file holds joint positions, not the poses")
  add_test(NAME UmbraCliBadArg.ExportFormat
    COMMAND umbra export ${CMAKE_CURRENT_SOURCE_DIR}/main.cc --format fbx --out x)
  set_tests_properties(UmbraCliBadArg.ExportFormat PROPERTIES
    PASS_REGULAR_EXPRESSION "--format: fbx not in")
  add_test(NAME UmbraCliBadArg.ExportInputKind
    COMMAND umbra export ${CMAKE_CURRENT_SOURCE_DIR}/main.cc --format trc --out x.trc)
  set_tests_properties(UmbraCliBadArg.ExportInputKind PROPERTIES
    PASS_REGULAR_EXPRESSION "main.cc: expected an umbra motion file \\(.json\\), a joint CSV")
  # umbra overlay: RUN must hold a motion.
  add_test(NAME UmbraCliBadArg.OverlayMissingRun
    COMMAND umbra overlay ${CMAKE_CURRENT_BINARY_DIR}/no-such-run --out unused)
  set_tests_properties(UmbraCliBadArg.OverlayMissingRun PROPERTIES
    PASS_REGULAR_EXPRESSION "no-such-run: missing: expected a tracking output folder")
  # The old spelling of --thesis-only is refused with the new one; --help lists the strategies.
  add_test(NAME UmbraCliBadArg.TrackNoRefine COMMAND umbra track x --out unused --no-refine)
  set_tests_properties(UmbraCliBadArg.TrackNoRefine PROPERTIES
    PASS_REGULAR_EXPRESSION "--no-refine: .*--thesis-only switches them off")
  add_test(NAME UmbraCli.TrackHelpListsTheStrategies COMMAND umbra track --help)
  set_tests_properties(UmbraCli.TrackHelpListsTheStrategies PROPERTIES
    PASS_REGULAR_EXPRESSION "Sampling strategy: apf, apf_csd, apf_vsd, bihs, .*sir, or a strategy"
    FAIL_REGULAR_EXPRESSION "apf-")
  # An unknown segmentation method is refused before any capture is read.
  add_test(NAME UmbraCliBadArg.TrackSegmentation
    COMMAND umbra track does-not-matter --out unused --segmentation grabcut)
  add_test(NAME UmbraCliBadArg.SegmentMethod
    COMMAND umbra segment does-not-matter --out unused --method grabcut)
  add_test(NAME UmbraCliBadArg.EvalSegmentation
    COMMAND umbra eval --truth ${PROJECT_SOURCE_DIR}/CMakeLists.txt
      --estimate ${PROJECT_SOURCE_DIR}/CMakeLists.txt --segmentation grabcut)
  set_tests_properties(UmbraCliBadArg.TrackSegmentation UmbraCliBadArg.EvalSegmentation
    PROPERTIES PASS_REGULAR_EXPRESSION
    "--segmentation: unknown segmentation method 'grabcut'; expected one of codebook\\|median\\|mog2\\|knn")
  set_tests_properties(UmbraCliBadArg.SegmentMethod PROPERTIES PASS_REGULAR_EXPRESSION
    "--method: unknown segmentation method 'grabcut'; expected one of codebook\\|median\\|mog2\\|knn")
endif()

# umbra capture new / calibrate: bad options are refused naming them; on uu-seated (when the
# shared data is there) the whole path from videos to a validated capture, and the board check.
if(UMBRA_BUILD_TESTS)
  add_test(NAME UmbraCliBadArg.CaptureNewMissingFolder
    COMMAND umbra capture new --out unused --video /nonexistent/{cam}/video.avi
      --calibration /nonexistent/{cam}/config.xml)
  set_tests_properties(UmbraCliBadArg.CaptureNewMissingFolder PROPERTIES
    PASS_REGULAR_EXPRESSION "--video: folder not found: /nonexistent")
  add_test(NAME UmbraCliBadArg.CaptureNewOffset
    COMMAND umbra capture new --out unused --video v.avi --calibration c.xml --offset cam2)
  set_tests_properties(UmbraCliBadArg.CaptureNewOffset PROPERTIES
    PASS_REGULAR_EXPRESSION "--offset: expected CAMERA=FRAMES")
  foreach(board 8x6 0x6:115)
    add_test(NAME UmbraCliBadArg.CalibrateBoard_${board}
      COMMAND umbra calibrate check --board ${board} --calibration c.xml --video v.avi)
    set_tests_properties(UmbraCliBadArg.CalibrateBoard_${board} PROPERTIES
      PASS_REGULAR_EXPRESSION "--board: .*(COLSxROWS:SQUARE|at least 2x2)")
  endforeach()
  set(uu "${UMBRA_SHARED_DIR}/data/real/uu-seated")
  if(EXISTS "${uu}/cam4/checkerboard.avi")
    add_test(NAME UmbraCli.CaptureNewUuSeated
      COMMAND umbra capture new --force --out ${CMAKE_CURRENT_BINARY_DIR}/uu_capture
        --video ${uu}/{cam}/video.avi --calibration ${uu}/{cam}/config.xml
        --background ${uu}/{cam}/background.avi
        --board-video ${uu}/{cam}/checkerboard.avi --board 8x6:115)
    set_tests_properties(UmbraCli.CaptureNewUuSeated PROPERTIES
      PASS_REGULAR_EXPRESSION "426 frames \\(0..425\\).*read back and validated")
    add_test(NAME UmbraCli.CalibrateCheckUuSeated
      COMMAND umbra calibrate check --board 8x6:115 --calibration ${uu}/{cam}/config.xml
        --video ${uu}/{cam}/checkerboard.avi)
    set_tests_properties(UmbraCli.CalibrateCheckUuSeated PROPERTIES
      PASS_REGULAR_EXPRESSION "ok: the calibration measures")
    add_test(NAME UmbraCli.CalibrateCheckUuSeatedAlternative
      COMMAND umbra calibrate check --json --board 8x6:115 --calibration ${uu}/{cam}/config_alt.xml
        --video ${uu}/{cam}/checkerboard.avi)
    set_tests_properties(UmbraCli.CalibrateCheckUuSeatedAlternative PROPERTIES
      PASS_REGULAR_EXPRESSION "\\],\"ok\":false,\"tolerance\":0.05")
  endif()
endif()

# The chapter-6 commands refuse bad files and values with a message naming them.
if(UMBRA_BUILD_TESTS)
  set(UMBRA_NO_FILE ${CMAKE_CURRENT_BINARY_DIR}/no-such-file)
  add_test(NAME UmbraCliBadArg.GraphInfoMissing COMMAND umbra graph info ${UMBRA_NO_FILE}.umg)
  set_tests_properties(UmbraCliBadArg.GraphInfoMissing PROPERTIES
    PASS_REGULAR_EXPRESSION "no-such-file.umg: cannot open the motion graph")
  add_test(NAME UmbraCliBadArg.GraphInfoNotAGraph COMMAND umbra graph info ${PROJECT_SOURCE_DIR}/README.md)
  set_tests_properties(UmbraCliBadArg.GraphInfoNotAGraph PROPERTIES
    PASS_REGULAR_EXPRESSION "README.md, byte 0: not an umbra motion graph")
  add_test(NAME UmbraCliBadArg.GraphBuildMissingInput COMMAND umbra graph build ${UMBRA_NO_FILE}.json --out unused.umg)
  set_tests_properties(UmbraCliBadArg.GraphBuildMissingInput PROPERTIES
    PASS_REGULAR_EXPRESSION "no-such-file.json: no such file or folder")
  add_test(NAME UmbraCliBadArg.GraphBuildEpsSn COMMAND umbra graph build builtin:wave --out unused.umg --eps-sn -3)
  set_tests_properties(UmbraCliBadArg.GraphBuildEpsSn PROPERTIES
    PASS_REGULAR_EXPRESSION "--eps-sn: expected a finite number >= 0, got '-3'")
  add_test(NAME UmbraCliBadArg.GraphBuildSet COMMAND umbra graph build builtin:wave --out unused.umg --set nope)
  set_tests_properties(UmbraCliBadArg.GraphBuildSet PROPERTIES PASS_REGULAR_EXPRESSION "--set")
  add_test(NAME UmbraCliBadArg.GraphBuildBadLabels
    COMMAND umbra graph build builtin:wave --labels ${PROJECT_SOURCE_DIR}/README.md --out unused.umg)
  set_tests_properties(UmbraCliBadArg.GraphBuildBadLabels PROPERTIES
    PASS_REGULAR_EXPRESSION "README.md, line [0-9]+: expected a frame labels header")
  add_test(NAME UmbraCliBadArg.RecognizeMissingGraph COMMAND umbra recognize builtin:wave --graph ${UMBRA_NO_FILE}.umg)
  set_tests_properties(UmbraCliBadArg.RecognizeMissingGraph PROPERTIES
    PASS_REGULAR_EXPRESSION "no-such-file.umg: cannot open the motion graph")
  add_test(NAME UmbraCliBadArg.EvalLabelsMissing
    COMMAND umbra eval-labels --truth ${UMBRA_NO_FILE}.csv --estimate ${UMBRA_NO_FILE}.csv)
  set_tests_properties(UmbraCliBadArg.EvalLabelsMissing PROPERTIES
    PASS_REGULAR_EXPRESSION "no-such-file.csv: cannot open the labels file")
  add_test(NAME UmbraCliBadArg.EvalLabelsBadHeader
    COMMAND umbra eval-labels --truth ${PROJECT_SOURCE_DIR}/README.md --estimate ${PROJECT_SOURCE_DIR}/README.md)
  set_tests_properties(UmbraCliBadArg.EvalLabelsBadHeader PROPERTIES
    PASS_REGULAR_EXPRESSION "README.md, line [0-9]+: expected a frame labels header")
  add_test(NAME UmbraCliBadArg.ActivitiesNoFolder
    COMMAND umbra experiment activities --train ${UMBRA_NO_FILE} --out ${CMAKE_CURRENT_BINARY_DIR}/unused-activities)
  set_tests_properties(UmbraCliBadArg.ActivitiesNoFolder PROPERTIES
    PASS_REGULAR_EXPRESSION "no-such-file: not a folder")
  add_test(NAME UmbraCliBadArg.SequenceRepeat COMMAND umbra sequence --clips builtin:wave --repeat 0 --out unused.json)
  set_tests_properties(UmbraCliBadArg.SequenceRepeat PROPERTIES PASS_REGULAR_EXPRESSION "--repeat")
  add_test(NAME UmbraCliBadArg.SequenceMissingClip COMMAND umbra sequence --clips ${UMBRA_NO_FILE}.bvh --out unused.json)
  set_tests_properties(UmbraCliBadArg.SequenceMissingClip PROPERTIES
    PASS_REGULAR_EXPRESSION "no such file: .*no-such-file.bvh")
  add_test(NAME UmbraCliBadArg.ExperimentThesisNeedsOut COMMAND umbra experiment --frames 3)
  set_tests_properties(UmbraCliBadArg.ExperimentThesisNeedsOut PROPERTIES
    PASS_REGULAR_EXPRESSION "--out: expected an output folder")
endif()

# The bad-input suite of the whole command line (badarg/cases.txt).
if(UMBRA_BUILD_TESTS)
  add_subdirectory(badarg)
endif()
