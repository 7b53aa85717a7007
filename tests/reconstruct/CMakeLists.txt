add_executable(test_reconstruct test_reconstruct.c test_scans.c synth.c scene.c truth.c)
target_link_libraries(test_reconstruct PRIVATE reconstruct calib stcv PkgConfig::CJSON m)

foreach(c synthetic_8bit synthetic_16bit no_ambient empty_frame bad_input midpoint)
  add_test(NAME reconstruct.detect.${c} COMMAND test_reconstruct ${c})
endforeach()
foreach(c scene_8bit scene_16bit)
  add_test(NAME reconstruct.label.${c} COMMAND test_reconstruct ${c})
endforeach()

# The detection benchmark's driver (tests/bench/detect.sh runs it; not a test).
add_executable(detect_bench ${STATION_SOURCE_DIR}/tests/bench/detect_bench.c truth.c)
target_link_libraries(detect_bench PRIVATE reconstruct calib stcv m)
