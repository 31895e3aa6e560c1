# image: binary region masks (run-length rows), morphology, connected components, and the
# hot-path shape error of rendered spans against a foreground index (Eq. 4.20-4.26).
umbra_add_module(image
  SOURCES mask.cc row_spans.cc morphology.cc components.cc foreground_index.cc bit_mask.cc
  DEPS umbra::util ${OpenCV_LIBS} Eigen3::Eigen)

umbra_add_test(umbra_image_test
  SOURCES mask_test.cc mask_badarg_test.cc
  DEPS umbra::image GTest::gmock)
