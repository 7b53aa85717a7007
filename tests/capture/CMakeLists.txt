# capture: sequence (fake clock, simulated projector, replay camera),
# projector safety, replay, V4L2 conversions, trigger debounce.
add_executable(test_capture test_capture.c)
target_link_libraries(test_capture PRIVATE capture)
set(capture_cases
  sequence.clean_8bit sequence.clean_16bit sequence.naive_is_caught
  sequence.stale_queue sequence.average sequence.timeout_off
  sequence.enodev_off sequence.failed_frame_off sequence.maxon
  projector.maxon_fake_clock projector.watchdog_thread projector.close_off
  projector.sigterm_child projector.sigint_child projector.exit_child
  projector.bad_config projector.on_fraction
  replay.by_state replay.bad_dir
  v4l2.y10 v4l2.y10p v4l2.y16_grey v4l2.yuyv v4l2.mjpeg v4l2.open_errors
  trigger.debounce trigger.bad_chip devices.list errors.strerror)
foreach(c ${capture_cases})
  add_test(NAME capture.${c} COMMAND test_capture ${c})
  set_tests_properties(capture.${c} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60)
endforeach()
add_test(NAME capture.replay.fixture_scan COMMAND test_capture replay.fixture_scan
  ${STATION_SOURCE_DIR}/fixtures/scans/adolescent-mild)
set_tests_properties(capture.replay.fixture_scan PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60)
