# cv/: the C face over OpenCV. One binary, one add_test per case.
add_executable(test_cv test_cv.c)
target_link_libraries(test_cv PRIVATE stcv)
foreach(case image_roundtrip_8 image_roundtrip_16 image_png_deterministic image_png_levels
             image_corrupt image_missing image_bad_args strerror)
  add_test(NAME cv.${case} COMMAND test_cv ${case})
endforeach()
