# fixtures/sim: the station simulator checked against its own ground truth.
add_executable(test_sim test_sim.c)
target_link_libraries(test_sim PRIVATE stsim)
foreach(case projector_roundtrip camera_roundtrip rng truth_fixture
             truth_malformed meta_malformed fixture_images)
  add_test(NAME sim.model.${case} COMMAND test_sim ${case} ${STATION_SOURCE_DIR})
endforeach()
foreach(case centroid_scan centroid_calib occluded_absent count_matches
             chessboard_order)
  add_test(NAME sim.render.${case} COMMAND test_sim ${case} ${STATION_SOURCE_DIR})
endforeach()
# Regenerating a committed scan and one calibration pose gives the same bytes.
foreach(which adolescent-normal calib/std)
  string(REPLACE "/" "-" tag ${which})
  add_test(NAME sim.regen.${tag}
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/regen_check.sh
                   $<TARGET_FILE:station-sim> ${STATION_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/regen ${which})
endforeach()
add_test(NAME sim.cli.help COMMAND station-sim --help)
set_tests_properties(sim.cli.help PROPERTIES PASS_REGULAR_EXPRESSION "station-sim scan +--out DIR")
# Bad arguments exit 2 with a message naming the option.
add_test(NAME sim.cli.bad_args
         COMMAND sh -c "\"$0\" scan --out x --preset nope; test $? -eq 2 && \"$0\" scan --out x --seed -1; test $? -eq 2 && \"$0\" calib --out x --hair; test $? -eq 2"
                 $<TARGET_FILE:station-sim>)
