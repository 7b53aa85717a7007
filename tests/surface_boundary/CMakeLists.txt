# surface.boundary.*: boundary generation (thesis 3.5.3 and beyond) and the
# boundary from labels. One add_test per case.
add_executable(test_surface_boundary test_boundary.c lattice.c)
target_link_libraries(test_surface_boundary PRIVATE surface m)

foreach(case rect notch notch_narrow notch_thesis_only waist arms back
    fig3_17_coarse fig3_17_fine fig3_19 fig3_20 fig3_22
    random_lattices random_uniform deleted errors
    labels_rect labels_concave labels_holes labels_dup labels_two_parts
    labels_jump_arm labels_jump_fragment)
  add_test(NAME surface.boundary.${case} COMMAND test_surface_boundary ${case})
endforeach()
add_test(NAME surface.boundary.fixture_back
  COMMAND test_surface_boundary fixture_back ${STATION_SOURCE_DIR}/fixtures/points/back_2000/A)

# The self-intersection check's grid against the ordered scan (the test
# compiles surface/boundary.c itself to reach its static functions).
add_executable(test_surface_crossing crossing.c)
target_link_libraries(test_surface_crossing PRIVATE surface m)
add_test(NAME surface.boundary.crossing_grid COMMAND test_surface_crossing 20000)

# Not a test: `bench_surface_boundary fixtures/points/back_2000/A` prints the
# time of each boundary method.
add_executable(bench_surface_boundary bench_boundary.c lattice.c)
target_link_libraries(bench_surface_boundary PRIVATE surface m)
