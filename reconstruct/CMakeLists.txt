file(GLOB reconstruct_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
station_add_module(reconstruct SOURCES ${reconstruct_sources} LIBS calib stcv m)
# Optimised builds: -O3 for detection's and labelling's loops (loop vectorisation
# and unrolling; floating-point semantics as at -O2, results identical).
target_compile_options(reconstruct PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O3>)
