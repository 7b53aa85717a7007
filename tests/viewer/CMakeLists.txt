# viewer.<group>.<case>: the pure parts, the offscreen EGL renderer
# (snapshot.*) and the GLFW windows under Xvfb (window.*).
add_executable(viewer_tests test_viewer.c synth.c)
target_link_libraries(viewer_tests PRIVATE viewer surface PkgConfig::GLFW PkgConfig::PNG m)

set(viewer_pure_cases
  scene.bad_input scene.bounds_area scene.asym_symmetric scene.asym_hump
  view.steps
  editor.script editor.refusals editor.undo editor.click_zoom
  editor.bad_input editor.clockwise)
set(viewer_egl_cases
  snapshot.coverage snapshot.light snapshot.edges snapshot.back_side
  snapshot.asymmetry snapshot.png snapshot.editor snapshot.preview)
set(viewer_window_cases
  window.open window.keys window.mouse window.editor window.preview)

foreach(c ${viewer_pure_cases})
  add_test(NAME viewer.${c} COMMAND viewer_tests ${c})
  set_tests_properties(viewer.${c} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60)
endforeach()
# Mesa's llvmpipe may trip the sanitizers: label nosan (run in the normal build).
foreach(c ${viewer_egl_cases})
  add_test(NAME viewer.${c} COMMAND viewer_tests ${c})
  set_tests_properties(viewer.${c} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60 LABELS nosan)
endforeach()
foreach(c ${viewer_window_cases})
  add_test(NAME viewer.${c}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_xvfb.sh $<TARGET_FILE:viewer_tests> ${c})
  set_tests_properties(viewer.${c} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60 LABELS nosan
    RUN_SERIAL TRUE)
endforeach()

# The commands (`station view`, `station edit-boundary`) on fixture models.
add_executable(viewer_fixture make_fixture.c synth.c)
target_link_libraries(viewer_fixture PRIVATE surface m)
set(viewer_cmd_cases view_bad_input view_no_display edit_script edit_refused edit_bad_input)
set(viewer_cmd_egl_cases view_snapshot edit_snapshot preview)
foreach(c ${viewer_cmd_cases} ${viewer_cmd_egl_cases})
  add_test(NAME viewer.cmd.${c}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cmd_test.sh ${c} $<TARGET_FILE:station>
            $<TARGET_FILE:viewer_fixture> ${CMAKE_CURRENT_BINARY_DIR}/cmd ${STATION_SOURCE_DIR})
  set_tests_properties(viewer.cmd.${c} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60)
endforeach()
foreach(c ${viewer_cmd_egl_cases})
  set_tests_properties(viewer.cmd.${c} PROPERTIES LABELS nosan)
endforeach()
