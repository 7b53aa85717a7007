file(GLOB reconstruct_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
station_add_module(reconstruct SOURCES ${reconstruct_sources} LIBS calib stcv m)
