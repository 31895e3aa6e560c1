# Builds the inputs of the bad-input cases (cases.txt) into FIX: a tiny valid capture simulated
# with umbra itself, a tiny BVH, the motion and joints retargeted from it, and broken copies of
# each (one fault per file). Needs no shared data.
# cmake -DUMBRA=<binary> -DFIX=<folder> -DSRC=<this folder> -P make_fixtures.cmake
cmake_minimum_required(VERSION 3.20)

function(run)
  execute_process(COMMAND "${UMBRA}" ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out
    ERROR_VARIABLE err)
  if(NOT rc STREQUAL "0")
    message(FATAL_ERROR "umbra ${ARGN}: exit ${rc}\n${out}${err}")
  endif()
endfunction()

# Writes FIX/<to>: FIX/<from> with `match` (a regular expression) replaced by `with`; the match
# must exist, so a change of the file formats cannot silently make a case test nothing.
function(variant from to match with)
  file(READ "${FIX}/${from}" text)
  if(NOT text MATCHES "${match}")
    message(FATAL_ERROR "${from}: no match for '${match}'")
  endif()
  string(REGEX REPLACE "${match}" "${with}" text "${text}")
  get_filename_component(dir "${FIX}/${to}" DIRECTORY)
  file(MAKE_DIRECTORY "${dir}")
  file(WRITE "${FIX}/${to}" "${text}")
endfunction()

# A capture whose capture.toml differs from the valid one: it lives in FIX/<name>/ and reads
# the valid capture's files through ../cap/.
function(capture_variant name match with)
  file(READ "${FIX}/cap/capture.toml" text)
  string(REGEX REPLACE "= \"(calibration|images|groundtruth|background)/" "= \"../cap/\\1/"
    text "${text}")
  file(MAKE_DIRECTORY "${FIX}/${name}")
  file(WRITE "${FIX}/${name}/capture.toml" "${text}")
  variant("${name}/capture.toml" "${name}/capture.toml" "${match}" "${with}")
endfunction()

# A capture whose cam1 calibration (OpenCV XML) has `match` replaced.
function(calibration_variant name match with)
  capture_variant(${name} "calibration = \"../cap/calibration/cam1.xml\""
    "calibration = \"cam1.xml\"")
  variant("cap/calibration/cam1.xml" "${name}/cam1.xml" "${match}" "${with}")
endfunction()

file(REMOVE_RECURSE "${FIX}")
file(MAKE_DIRECTORY "${FIX}")
run(simulate --motion builtin:wave --frames 3 --background-frames 2 --out "${FIX}/cap" -q)
configure_file("${SRC}/tiny.bvh" "${FIX}/tiny.bvh" COPYONLY)
run(import-bvh "${FIX}/tiny.bvh" --out "${FIX}/motion.json" --joints "${FIX}/joints.csv" -q)
file(WRITE "${FIX}/empty.txt" "")
file(WRITE "${FIX}/text.txt" "not a file of any umbra format\n")
file(MAKE_DIRECTORY "${FIX}/emptydir")
# A folder where `umbra eval` would write errors.csv over an input of the same name.
configure_file("${FIX}/joints.csv" "${FIX}/evalrun/errors.csv" COPYONLY)

# BVH: one fault each.
variant(tiny.bvh bvh/zero_leg.bvh "OFFSET 0 -42 0" "OFFSET 0 0 0")
variant(tiny.bvh bvh/zero_arm.bvh "OFFSET 0 -28 0" "OFFSET 0 0 0")
variant(tiny.bvh bvh/zero_all.bvh "OFFSET [-0-9.]+ [-0-9.]+ [-0-9.]+" "OFFSET 0 0 0")
variant(tiny.bvh bvh/offset_nan.bvh "OFFSET 10 0 0" "OFFSET nan 0 0")
variant(tiny.bvh bvh/offset_inf.bvh "OFFSET 10 0 0" "OFFSET inf 0 0")
variant(tiny.bvh bvh/offset_huge.bvh "OFFSET 10 0 0" "OFFSET 1e300 0 0")
variant(tiny.bvh bvh/offset_1e8.bvh "OFFSET 0 -42 0" "OFFSET 0 -1e8 0")
variant(tiny.bvh bvh/angle_huge.bvh "\nMOTION\nFrames: 3\nFrame Time: 0.04\n0 90 "
  "\nMOTION\nFrames: 3\nFrame Time: 0.04\n0 90 1e308 ")
variant(tiny.bvh bvh/angle_nan.bvh "\nMOTION\nFrames: 3\nFrame Time: 0.04\n0 90 "
  "\nMOTION\nFrames: 3\nFrame Time: 0.04\n0 90 nan ")
variant(tiny.bvh bvh/frame_time_zero.bvh "Frame Time: 0.04" "Frame Time: 0")
variant(tiny.bvh bvh/frame_time_nan.bvh "Frame Time: 0.04" "Frame Time: nan")
variant(tiny.bvh bvh/frames_huge.bvh "Frames: 3" "Frames: 4294967297")
variant(tiny.bvh bvh/frames_negative.bvh "Frames: 3" "Frames: -3")
variant(tiny.bvh bvh/frames_more.bvh "Frames: 3" "Frames: 4")
variant(tiny.bvh bvh/no_motion.bvh "\nMOTION\n.*" "\n")
variant(tiny.bvh bvh/no_arms.bvh "LeftArm" "LeftBicep")
variant(tiny.bvh bvh/channels_7.bvh "CHANNELS 6 " "CHANNELS 7 ")

# Motion files (JSON): one fault each.
variant(motion.json motion/angle_huge.json "(\"frames\": \\[[ \n]*\\[[ \n]*)[-0-9.e+]+" "\\11e308")
variant(motion.json motion/fps_zero.json "\"fps\": 25.0" "\"fps\": 0")
variant(motion.json motion/fps_huge.json "\"fps\": 25.0" "\"fps\": 1e30")
variant(motion.json motion/fps_negative.json "\"fps\": 25.0" "\"fps\": -25")
variant(motion.json motion/version_2.json "\"version\": 1" "\"version\": 2")
variant(motion.json motion/format.json "\"umbra-motion\"" "\"umbra-shape\"")
variant(motion.json motion/set.json "\"parameter_set\": \"tracking\"" "\"parameter_set\": \"nope\"")
variant(motion.json motion/truncated.json "\"parameter_set\".*" "")

# Joint CSVs: one fault each.
file(STRINGS "${FIX}/joints.csv" rows)
list(GET rows 0 header)
list(GET rows 1 row0)
list(GET rows 2 row1)
list(GET rows 3 row2)
string(REGEX REPLACE "^0,0.000000,[-0-9.]+," "0,0.000000,nan," row0_nan "${row0}")
string(REGEX REPLACE "^0,0.000000,[-0-9.]+," "0,0.000000,inf," row0_inf "${row0}")
string(REGEX REPLACE "^0,0.000000,[-0-9.]+," "0,0.000000,1e308," row0_huge "${row0}")
string(REGEX REPLACE "^1," "1.5," row1_frac "${row1}")
string(REGEX REPLACE "^1," "-1," row1_negative "${row1}")
string(REGEX REPLACE ",[-0-9.]+$" "" row2_short "${row2}")
file(WRITE "${FIX}/csv/nan.csv" "${header}\n${row0_nan}\n${row1}\n${row2}\n")
file(WRITE "${FIX}/csv/inf.csv" "${header}\n${row0_inf}\n${row1}\n${row2}\n")
file(WRITE "${FIX}/csv/huge.csv" "${header}\n${row0_huge}\n${row1}\n${row2}\n")
file(WRITE "${FIX}/csv/duplicate.csv" "${header}\n${row0}\n${row1}\n${row1}\n${row2}\n")
file(WRITE "${FIX}/csv/fraction.csv" "${header}\n${row0}\n${row1_frac}\n${row2}\n")
file(WRITE "${FIX}/csv/negative_frame.csv" "${header}\n${row0}\n${row1_negative}\n${row2}\n")
file(WRITE "${FIX}/csv/short_row.csv" "${header}\n${row0}\n${row1}\n${row2_short}\n")
file(WRITE "${FIX}/csv/header_only.csv" "${header}\n")
file(WRITE "${FIX}/csv/no_header.csv" "${row0}\n${row1}\n")
file(WRITE "${FIX}/csv/unordered.csv" "${header}\n${row1}\n${row0}\n${row2}\n")

# capture.toml: one fault each (the valid capture's files read through ../cap/).
capture_variant(cap_fps_nan "fps = 25.0" "fps = nan")
capture_variant(cap_fps_inf "fps = 25.0" "fps = inf")
capture_variant(cap_fps_huge "fps = 25.0" "fps = 1e30")
capture_variant(cap_fps_zero "fps = 25.0" "fps = 0.0")
capture_variant(cap_fps_negative "fps = 25.0" "fps = -25.0")
capture_variant(cap_count_wide "count = 3" "count = 4294967297")
capture_variant(cap_count_negative "count = 3" "count = -3")
capture_variant(cap_count_zero "count = 3" "count = 0")
capture_variant(cap_count_float "count = 3" "count = 3.5")
capture_variant(cap_start_wide "start = 0" "start = 4294967296")
capture_variant(cap_start_negative "start = 0" "start = -1")
capture_variant(cap_version_wide "version = 1" "version = 4294967297")
capture_variant(cap_version_2 "version = 1" "version = 2")
capture_variant(cap_format "format = \"umbra-capture\"" "format = \"other\"")
capture_variant(cap_pose_huge "values = \\[[-0-9.e]+," "values = [1e300,")
capture_variant(cap_pose_nan "values = \\[[-0-9.e]+," "values = [nan,")
capture_variant(cap_pose_inf "values = \\[[-0-9.e]+," "values = [inf,")
capture_variant(cap_pose_short "values = \\[[-0-9.e]+," "values = [")
capture_variant(cap_image_size "image_size = \\[384, 288\\]" "image_size = [-384, 288]")
capture_variant(cap_background_frames "background_frames = 2\n" "background_frames = 4294967297\n")
capture_variant(cap_no_cameras "\\[\\[cameras\\]\\]" "[[kameras]]")
capture_variant(cap_syntax "fps = 25.0" "fps = = 25.0")
capture_variant(cap_missing_images "images/cam1/" "images/nocam/")
capture_variant(cap_pattern "images/cam1/%06d.png" "images/cam1/%99999d.png")
capture_variant(cap_floor_nan "floor_z = 0.0" "floor_z = nan")

# Calibration (OpenCV XML of cam1): one fault each.
calibration_variant(cal_focal_tiny "3.8139227393854111e\\+02 0\\. 1\\.9150000000000000e\\+02"
  "1e-300 0. 1.9150000000000000e+02")
calibration_variant(cal_focal_negative "3.8139227393854111e\\+02 0\\. 1\\.9150000000000000e\\+02"
  "-3.8e+02 0. 1.9150000000000000e+02")
calibration_variant(cal_focal_zero "3.8139227393854111e\\+02 0\\. 1\\.9150000000000000e\\+02"
  "0. 0. 1.9150000000000000e+02")
calibration_variant(cal_focal_nan "3.8139227393854111e\\+02 0\\. 1\\.9150000000000000e\\+02"
  ".nan 0. 1.9150000000000000e+02")
calibration_variant(cal_focal_inf "3.8139227393854111e\\+02 0\\. 1\\.9150000000000000e\\+02"
  ".inf 0. 1.9150000000000000e+02")
calibration_variant(cal_focal_huge "3.8139227393854111e\\+02 0\\. 1\\.9150000000000000e\\+02"
  "1e300 0. 1.9150000000000000e+02")
calibration_variant(cal_no_matrix "<camera_matrix" "<kamera_matrix")
calibration_variant(cal_translation_nan "<translation_vectors type_id=\"opencv-matrix\">\n  <rows>3</rows>\n  <cols>1</cols>\n  <dt>d</dt>\n  <data>\n    [-0-9.e+]+"
  "<translation_vectors type_id=\"opencv-matrix\">\n  <rows>3</rows>\n  <cols>1</cols>\n  <dt>d</dt>\n  <data>\n    .nan")
# A capture whose cam1 frame 1 is a PNG cut in half (as by a full disk or an interrupted copy).
capture_variant(cap_truncated_png "images = \"../cap/images/cam1/" "images = \"cam1/")
file(COPY "${FIX}/cap/images/cam1/" DESTINATION "${FIX}/cap_truncated_png/cam1")
file(SIZE "${FIX}/cap/images/cam1/000001.png" png_size)
math(EXPR half "${png_size} / 2")
execute_process(COMMAND head -c ${half} "${FIX}/cap/images/cam1/000001.png"
  OUTPUT_FILE "${FIX}/cap_truncated_png/cam1/000001.png" RESULT_VARIABLE rc)
if(NOT rc STREQUAL "0")
  message(FATAL_ERROR "cannot truncate a PNG with head -c")
endif()
# A strategy file asking for an allocation-sized budget.
file(WRITE "${FIX}/strategy_budget.toml" "strategy = \"bihs\"\nbudget = 2000000000\n")
message(STATUS "bad-input fixtures in ${FIX}")
