# sim: the capture studio (thesis 4.6.1): builtin motions, rig presets, a z-buffer rasteriser,
# the room, clothing and camera model, and the writer of simulated capture directories.
umbra_add_module(sim
  SOURCES raster.cc builtin_motion.cc rig_presets.cc scene.cc appearance.cc studio.cc
  DEPS umbra::io umbra::camera umbra::body umbra::render opencv_core
  PRIVATE_DEPS ${OpenCV_LIBS} TBB::tbb tomlplusplus::tomlplusplus)
umbra_add_test(umbra_sim_test
  SOURCES raster_test.cc builtin_motion_test.cc rig_presets_test.cc studio_test.cc
  DEPS umbra::sim ${OpenCV_LIBS} GTest::gmock)
