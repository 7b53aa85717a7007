# McLain triangulation, exact predicates, constrained mode, robustness sets.
add_executable(test_surface_mclain test_mclain.c constrained.c validate.c)
target_link_libraries(test_surface_mclain PRIVATE surface m)

foreach(c lattice_40x50 square_grid hex_grid uniform clusters circle slivers
          huge tiny duplicates few collinear nonfinite deleted reuse random
          validator)
  add_test(NAME surface.mclain.${c} COMMAND test_surface_mclain ${c})
endforeach()

foreach(c orient_grid orient_near_line incircle_near incircle_integer
          degenerate_zero)
  add_test(NAME surface.predicates.${c} COMMAND test_surface_mclain ${c})
endforeach()

foreach(c fig_3_9 fig_3_13 fig_3_14 fig_5_2 back on_segment generated_boundary comb
          orientation_deleted errors random)
  add_test(NAME surface.constrained.${c}
           COMMAND test_surface_mclain constrained ${c})
endforeach()

# Every set of the peers' robustness suites (INDEX.md beside them).
set(robust_dir ${STATION_SHARED_DIR}/data/delaunay-robustness/bin)
file(GLOB robust_files ${robust_dir}/*.bin)
if(robust_files)
  foreach(f ${robust_files})
    get_filename_component(stem ${f} NAME_WE)
    add_test(NAME surface.robustness.${stem}
             COMMAND test_surface_mclain robust ${f})
    set_tests_properties(surface.robustness.${stem} PROPERTIES SKIP_RETURN_CODE 77)
  endforeach()
else()
  add_test(NAME surface.robustness.missing
           COMMAND test_surface_mclain robust-missing)
  set_tests_properties(surface.robustness.missing PROPERTIES SKIP_RETURN_CODE 77)
endif()
