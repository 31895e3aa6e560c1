# image: binary region masks (run-length rows), morphology, connected components, and the
# hot-path shape error of rendered spans against a foreground index (Eq. 4.20-4.26).
umbra_add_module(image
  SOURCES mask.cc row_spans.cc morphology.cc components.cc foreground_index.cc bit_mask.cc
    background_model.cc codebook_model.cc segmenter.cc clip_check.cc image_file.cc
  DEPS umbra::util opencv_core Eigen3::Eigen
  PRIVATE_DEPS ${OpenCV_LIBS})

umbra_add_test(umbra_image_test
  SOURCES mask_test.cc mask_badarg_test.cc background_model_test.cc codebook_model_test.cc
    segmenter_test.cc segmenter_badarg_test.cc image_file_test.cc
  DEPS umbra::image ${OpenCV_LIBS} GTest::gmock)

# Bit-packed rows count pixels with popcount; without -mpopcnt GCC calls a slow libgcc routine.
# Every x86-64 CPU since 2008 (x86-64-v2) has the instruction.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(bit_mask.cc foreground_index.cc PROPERTIES COMPILE_OPTIONS "-mpopcnt")
endif()

# RowSpans::Normalize and AddRowCrossings are on the hot path of every particle.
set_source_files_properties(row_spans.cc PROPERTIES COMPILE_OPTIONS "-O3")
# The codebook's per-pixel tests run once per pixel and frame.
set_source_files_properties(codebook_model.cc PROPERTIES COMPILE_OPTIONS "-O3")
