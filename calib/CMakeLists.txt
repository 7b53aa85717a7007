file(GLOB calib_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
station_add_module(calib SOURCES ${calib_sources} LIBS stcv m)
# Optimised builds: -O3 for the camera and projector models the labelling calls per dot (loop vectorisation
# and unrolling; floating-point semantics as at -O2, results identical).
target_compile_options(calib PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O3>)
