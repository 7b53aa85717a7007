# calib/: the station model, the calibration file, the calibration itself.
add_executable(test_calib_model test_model.c)
target_link_libraries(test_calib_model PRIVATE calib m)
foreach(case undistort_inverse ray_project dot_predict file_roundtrip
             file_missing_key file_garbage reference_pose)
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
foreach(case synthetic few_poses similar_poses bad_images)
  add_test(NAME calib.station.${case} COMMAND test_calib_station ${case})
endforeach()

# Camera calibration on OpenCV's real images against OpenCV's own result.
set(OPENCV_LEFT ${STATION_SHARED_DIR}/data/opencv-calib-left)
add_executable(test_calib_camera test_camera.c)
target_link_libraries(test_calib_camera PRIVATE calib m)
add_test(NAME calib.camera.opencv_left COMMAND test_calib_camera opencv_left ${OPENCV_LEFT})
add_test(NAME calib.camera.errors COMMAND test_calib_camera errors)
# The same through the command line: `station calibrate camera`, then compared.
add_test(NAME calib.camera.cli_run
  COMMAND sh -c "[ -d \"$2\" ] || exit 77; exec \"$0\" calibrate camera --board 9x6 --square 25 --fix-aspect -o \"$1\" \"$2\"/left*.jpg"
          $<TARGET_FILE:station> ${CMAKE_CURRENT_BINARY_DIR}/left_camera.yml ${OPENCV_LEFT})
add_test(NAME calib.camera.cli_opencv_left
  COMMAND test_calib_camera compare ${CMAKE_CURRENT_BINARY_DIR}/left_camera.yml ${OPENCV_LEFT}/left_intrinsics.yml)
set_tests_properties(calib.camera.opencv_left calib.camera.cli_run calib.camera.cli_opencv_left
  PROPERTIES SKIP_RETURN_CODE 77)
set_tests_properties(calib.camera.cli_run PROPERTIES FIXTURES_SETUP calib_left)
set_tests_properties(calib.camera.cli_opencv_left PROPERTIES FIXTURES_REQUIRED calib_left)

# Station calibration of the committed fixture set, compared with the simulator's truth
# (only the test reads truth.json). Leaves calib_std.yml in this build directory.
set(CALIB_STD ${STATION_SOURCE_DIR}/fixtures/calib/std)
add_executable(test_calib_fixture test_fixture.c)
target_link_libraries(test_calib_fixture PRIVATE calib PkgConfig::CJSON m)
add_test(NAME calib.fixture.std_calibrate
  COMMAND sh -c "[ -f \"$2/capture.json\" ] || exit 77; exec \"$0\" calibrate station \"$2\" -o \"$1\""
          $<TARGET_FILE:station> ${CMAKE_CURRENT_BINARY_DIR}/calib_std.yml ${CALIB_STD})
add_test(NAME calib.fixture.std_truth
  COMMAND test_calib_fixture ${CMAKE_CURRENT_BINARY_DIR}/calib_std.yml ${CALIB_STD})
set_tests_properties(calib.fixture.std_calibrate calib.fixture.std_truth PROPERTIES SKIP_RETURN_CODE 77)
set_tests_properties(calib.fixture.std_calibrate PROPERTIES FIXTURES_SETUP calib_std)
set_tests_properties(calib.fixture.std_truth PROPERTIES FIXTURES_REQUIRED calib_std)
add_test(NAME calib.fixture.bad_input
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/bad_capture.sh $<TARGET_FILE:station> ${CALIB_STD}
          ${CMAKE_CURRENT_BINARY_DIR}/bad_capture ${OPENCV_LEFT}/left01.jpg)
set_tests_properties(calib.fixture.bad_input PROPERTIES SKIP_RETURN_CODE 77)
# A capture.json without the optional camera_poses (the key renamed, so unknown and
# ignored): the dot poses' boards alone still calibrate the station.
add_test(NAME calib.fixture.no_camera_poses
  COMMAND sh -c "[ -f \"$1/capture.json\" ] || exit 77; rm -rf \"$2\" && mkdir -p \"$2\" && cp \"$1\"/pose*.png \"$2\"/ && sed 's/\"camera_poses\"/\"camera_poses_unknown\"/' \"$1/capture.json\" > \"$2/capture.json\" && \"$0\" calibrate station \"$2\" -o \"$2/calib.yml\" 2>/dev/null | grep '12 poses used, 0 camera-only views' && test -s \"$2/calib.yml\""
          $<TARGET_FILE:station> ${CALIB_STD} ${CMAKE_CURRENT_BINARY_DIR}/no_camera_poses)
set_tests_properties(calib.fixture.no_camera_poses PROPERTIES SKIP_RETURN_CODE 77)
