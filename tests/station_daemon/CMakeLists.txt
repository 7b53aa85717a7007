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
