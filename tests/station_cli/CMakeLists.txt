# station.cli.*: the surface subcommands end to end on a copy of the
# committed back (fixtures/points/back_2000), in the build directory.
add_executable(station_check_model check_model.c)
target_link_libraries(station_check_model PRIVATE surface m)

# The fixture generator, until fixtures/CMakeLists.txt adds points/.
if(NOT TARGET station-gen-back)
  add_executable(station-gen-back ${STATION_SOURCE_DIR}/fixtures/points/gen_back.c)
  target_link_libraries(station-gen-back PRIVATE surface m)
endif()

set(cli_fixture ${STATION_SOURCE_DIR}/fixtures/points/back_2000)
set(cli_work ${CMAKE_CURRENT_BINARY_DIR}/work)
foreach(case model model_skip model_new_version model_final_bound model_edit deleted thesis exists
    bad_points bad_boundary export help)
  add_test(NAME station.cli.${case}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh ${case} $<TARGET_FILE:station>
      $<TARGET_FILE:station_check_model> ${cli_fixture} ${cli_work})
endforeach()

# The committed fixture is what the generator makes.
add_test(NAME station.cli.fixture_reproducible
  COMMAND sh -c "rm -rf '${cli_work}/gen' && mkdir -p '${cli_work}/gen' && '$<TARGET_FILE:station-gen-back>' '${cli_work}/gen' && cmp '${cli_work}/gen/A' '${cli_fixture}/A' && cmp '${cli_work}/gen/A.labels' '${cli_fixture}/A.labels'")
