file(GLOB calib_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
station_add_module(calib SOURCES ${calib_sources} LIBS stcv m)
