# Hardware in a VM: Debian's kernel under qemu with v4l2loopback, vivid,
# vimc and gpio-sim; our capture code runs inside (run-vm.sh). hw.vm boots
# the guest once and records every case; each hw.<case> reports its own
# line. Where the VM cannot start, all of them report SKIP. hw.vm runs
# alone (RUN_SERIAL): qemu's TCG takes both cores, and other suites have
# timing-sensitive cases.
#
# The guest program links the capture archive with a tiny OpenCV-free
# stand-in for cv/'s image functions (cvw_shim.c): OpenCV's libraries
# would make the initramfs ten times bigger. Only the stationd case
# (hw.stationd_capture: stationd and station themselves in the guest)
# brings them in; hwframe (host side) turns the fixture's PNGs into the
# raw frames the guest's virtual projector feeds.
add_executable(hwcapture hwcapture.c cvw_shim.c)
add_dependencies(hwcapture capture)
target_link_libraries(hwcapture PRIVATE $<TARGET_FILE:capture> PkgConfig::GPIOD PkgConfig::LIBCAMERA pthread stdc++)
add_executable(hwframe hwframe.c)
target_link_libraries(hwframe PRIVATE stcv)

set(hw_results ${CMAKE_CURRENT_BINARY_DIR}/vm-results.txt)
add_test(NAME hw.vm COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-vm.sh $<TARGET_FILE:hwcapture>
  ${CMAKE_CURRENT_BINARY_DIR}/vm ${hw_results}
  $<TARGET_FILE:stationd> $<TARGET_FILE:station> $<TARGET_FILE:hwframe> ${STATION_SOURCE_DIR})
set_tests_properties(hw.vm PROPERTIES FIXTURES_SETUP hwvm LABELS "nosan;hw"
  SKIP_RETURN_CODE 77 TIMEOUT 420 RUN_SERIAL TRUE)
foreach(c v4l2loopback_sequence gpio_watchdog gpio_active_low gpio_sigterm gpio_trigger
          vivid_formats devices libcamera_vimc v4l2_unplug v4l2_stall_projector_off
          stationd_capture)
  add_test(NAME hw.${c} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check-result.sh ${hw_results} hw.${c})
  set_tests_properties(hw.${c} PROPERTIES FIXTURES_REQUIRED hwvm LABELS "nosan;hw" SKIP_RETURN_CODE 77)
endforeach()
