file(GLOB surface_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
station_add_module(surface SOURCES ${surface_sources} LIBS m)
