add_executable(test_reconstruct test_reconstruct.c test_scans.c synth.c scene.c)
target_link_libraries(test_reconstruct PRIVATE reconstruct calib stcv PkgConfig::CJSON m)

foreach(c synthetic_8bit synthetic_16bit no_ambient empty_frame bad_input midpoint)
  add_test(NAME reconstruct.detect.${c} COMMAND test_reconstruct ${c})
endforeach()
foreach(c scene_8bit scene_16bit)
  add_test(NAME reconstruct.label.${c} COMMAND test_reconstruct ${c})
endforeach()
