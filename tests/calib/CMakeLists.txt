# calib/: the station model, the calibration file, the calibration itself.
add_executable(test_calib_model test_model.c)
target_link_libraries(test_calib_model PRIVATE calib m)
foreach(case undistort_inverse ray_project dot_predict file_roundtrip
             file_missing_key file_garbage)
  add_test(NAME calib.model.${case} COMMAND test_calib_model ${case})
endforeach()
add_test(NAME calib.file.opencv_reference
  COMMAND test_calib_model file_opencv ${STATION_SHARED_DIR}/data/opencv-calib-left)
add_test(NAME calib.file.save_load
  COMMAND test_calib_model save_load ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(calib.file.opencv_reference PROPERTIES SKIP_RETURN_CODE 77)

# Station calibration on poses rendered by the tests' own renderer.
add_executable(test_calib_station test_station.c synth.c)
target_link_libraries(test_calib_station PRIVATE calib m)
foreach(case synthetic few_poses bad_images)
  add_test(NAME calib.station.${case} COMMAND test_calib_station ${case})
endforeach()
