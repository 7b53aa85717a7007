# Camera backends (V4L2, libcamera behind a C header, replay), projector and
# trigger GPIO (libgpiod 1.6), the acquisition sequence. No geometry here.
file(GLOB capture_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
station_add_module(capture SOURCES ${capture_sources} LIBS stcv PkgConfig::GPIOD PkgConfig::LIBCAMERA pthread stdc++)
