add_executable(test_reconstruct test_reconstruct.c test_scans.c synth.c scene.c truth.c)
target_link_libraries(test_reconstruct PRIVATE reconstruct calib stcv PkgConfig::CJSON m)

# Detection on synthetic frames with known centres, bad input, triangulation.
foreach(c synthetic_8bit synthetic_16bit no_ambient touching empty_frame bad_input midpoint select)
  add_test(NAME reconstruct.detect.${c} COMMAND test_reconstruct ${c})
endforeach()
# Labelling and 3-D on a synthetic station with its own exact truth.
foreach(c scene_8bit scene_16bit)
  add_test(NAME reconstruct.label.${c} COMMAND test_reconstruct ${c})
endforeach()

# The simulator's fixture scans, with the calibration estimated from the
# calibration capture fixtures/calib/std (never the simulator's truth):
#   reconstruct.scan.*      detection rate, false dots, centroid RMS, zero
#                           mislabels, no wall point, coverage; 3-D printed
#   reconstruct.accuracy.*  3-D RMS <= 0.25 mm over the back (the system
#                           target: calibration and reconstruction together)
#   reconstruct.model.*     3-D RMS <= 0.25 mm with the simulator's own
#                           station model (meta.json): the reconstruction
#                           alone, without the calibration's error
set(recon_calib ${CMAKE_CURRENT_BINARY_DIR}/calib-std.yml)
add_test(NAME reconstruct.calib.std
  COMMAND station calibrate station ${STATION_SOURCE_DIR}/fixtures/calib/std -o ${recon_calib})
set_tests_properties(reconstruct.calib.std PROPERTIES FIXTURES_SETUP recon_calib)
file(GLOB recon_scans LIST_DIRECTORIES true ${STATION_SOURCE_DIR}/fixtures/scans/*)
foreach(dir ${recon_scans})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/truth.tsv)
    get_filename_component(scan ${dir} NAME)
    add_test(NAME reconstruct.scan.${scan}
      COMMAND test_reconstruct scan ${dir} --calib ${recon_calib} --min-points 0.9)
    add_test(NAME reconstruct.accuracy.${scan}
      COMMAND test_reconstruct scan ${dir} --calib ${recon_calib} --rms-max 0.25)
    set_tests_properties(reconstruct.scan.${scan} reconstruct.accuracy.${scan}
      PROPERTIES FIXTURES_REQUIRED recon_calib)
    add_test(NAME reconstruct.model.${scan}
      COMMAND test_reconstruct scan ${dir} --meta-calib --rms-max 0.25)
  endif()
endforeach()

# The command line: outputs and bad input.
set(recon_scan ${STATION_SOURCE_DIR}/fixtures/scans/adolescent-normal)
foreach(c ok threads help no_dots corrupt_png missing_file wrong_size calib_missing_key camera_only ambient_mismatch)
  add_test(NAME reconstruct.cli.${c}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli.sh $<TARGET_FILE:station> ${recon_scan} ${recon_calib} ${c})
  set_tests_properties(reconstruct.cli.${c} PROPERTIES FIXTURES_REQUIRED recon_calib
    ENVIRONMENT SCAN16=${STATION_SOURCE_DIR}/fixtures/scans/adolescent-dim)
endforeach()

# The detection benchmark's driver (tests/bench/detect.sh runs it; not a test).
add_executable(detect_bench ${STATION_SOURCE_DIR}/tests/bench/detect_bench.c truth.c)
target_link_libraries(detect_bench PRIVATE stationlib reconstruct calib stcv m)

# The parallel passes give the serial result bit for bit (8- and 16-bit scans).
add_executable(test_rec_parallel test_parallel.c)
target_link_libraries(test_rec_parallel PRIVATE stationlib reconstruct calib stcv m)
foreach(scan adolescent-normal adolescent-dim)
  add_test(NAME reconstruct.parallel.${scan}
    COMMAND test_rec_parallel ${recon_calib} ${STATION_SOURCE_DIR}/fixtures/scans/${scan})
  set_tests_properties(reconstruct.parallel.${scan} PROPERTIES FIXTURES_REQUIRED recon_calib)
endforeach()
