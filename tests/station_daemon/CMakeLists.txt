# The station's own half: config, store, daemon, replay pipeline.
file(GLOB t_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_executable(test_station_daemon ${t_sources})
target_link_libraries(test_station_daemon PRIVATE stationlib)

foreach(c defaults bad_values all_errors_counted unknown_key syntax print_roundtrip
          relative_paths peer_allowed)
  add_test(NAME station.config.${c} COMMAND test_station_daemon config_${c})
endforeach()
add_test(NAME station.config.repo_file COMMAND test_station_daemon config_repo_file
  ${STATION_SOURCE_DIR}/station.conf)

foreach(c patient_ids write_list fault_no_half_visit leftover_removed reindex)
  add_test(NAME station.store.${c} COMMAND test_station_daemon store_${c})
endforeach()

# The daemon and the replay run on a committed fixture scan, with a
# calibration made from the simulator's ground truth (so that they test the
# wiring, not the calibration). SKIP (77) while the fixtures are missing.
set(st_scan ${STATION_SOURCE_DIR}/fixtures/scans/adolescent-normal)
set(st_truth ${STATION_SOURCE_DIR}/fixtures/calib/std/truth.json)
if(TARGET stationd)
  add_test(NAME station.daemon.check_config COMMAND test_station_daemon daemon_check_config
    $<TARGET_FILE:stationd>)
  foreach(c notify_stop refuse_peer capture disk_full reload camera_faults)
    add_test(NAME station.daemon.${c} COMMAND test_station_daemon daemon_${c}
      $<TARGET_FILE:stationd> ${st_scan} ${st_truth})
  endforeach()
  add_test(NAME station.daemon.sigterm_mid_capture COMMAND test_station_daemon
    daemon_sigterm_mid_capture $<TARGET_FILE:stationd> $<TARGET_FILE:station> ${st_scan} ${st_truth})
  add_test(NAME station.daemon.soak COMMAND test_station_daemon daemon_soak
    $<TARGET_FILE:stationd> ${st_scan} ${st_truth} 500)
  set_tests_properties(station.daemon.soak PROPERTIES LABELS "soak;nosan" TIMEOUT 900)
endif()
foreach(c end_to_end bad_input)
  add_test(NAME station.replay.${c} COMMAND test_station_daemon replay_${c}
    $<TARGET_FILE:station> ${st_scan} ${st_truth})
endforeach()
# 12-bit data in 16-bit PNGs, dim light: the 16-bit path end to end.
add_test(NAME station.replay.end_to_end_16bit COMMAND test_station_daemon replay_end_to_end
  $<TARGET_FILE:station> ${STATION_SOURCE_DIR}/fixtures/scans/adolescent-dim ${st_truth})
add_test(NAME station.replay.cli_list_devices COMMAND test_station_daemon cli_list_devices
  $<TARGET_FILE:station>)
# The repository's station.conf with the calibration `station calibrate`
# makes from fixtures/calib/std (as the README's main job does). The limit
# is the thesis system's 2 mm and 80 % of the visible dots: the measured
# calibration currently carries a systematic offset of about 1.5 mm in x and
# labels fewer dots (the exact one: 0.03 mm RMS, 97 % of the dots).
set(st_calib ${CMAKE_CURRENT_BINARY_DIR}/calib-std.yml)
add_test(NAME station.replay.calibrate
  COMMAND station calibrate station ${STATION_SOURCE_DIR}/fixtures/calib/std -o ${st_calib})
set_tests_properties(station.replay.calibrate PROPERTIES FIXTURES_SETUP st_calib LABELS nosan)
add_test(NAME station.replay.repo_config COMMAND test_station_daemon replay_end_to_end
  $<TARGET_FILE:station> ${st_scan} ${st_truth} ${STATION_SOURCE_DIR}/station.conf ${st_calib} 2.0 80)
set_tests_properties(station.replay.repo_config PROPERTIES FIXTURES_REQUIRED st_calib)

get_property(st_tests DIRECTORY PROPERTY TESTS)
foreach(t ${st_tests})
  get_test_property(${t} TIMEOUT to)
  if(NOT to)
    set_tests_properties(${t} PROPERTIES TIMEOUT 120)
  endif()
  set_tests_properties(${t} PROPERTIES SKIP_RETURN_CODE 77)
endforeach()
find_package(Threads REQUIRED)
target_link_libraries(test_station_daemon PRIVATE Threads::Threads)
