# The composition root. Every .c here except the two mains and atomic.c
# goes into stationlib, which both programs link.
file(GLOB station_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
list(REMOVE_ITEM station_sources ${CMAKE_CURRENT_SOURCE_DIR}/main.c ${CMAKE_CURRENT_SOURCE_DIR}/stationd.c
  ${CMAKE_CURRENT_SOURCE_DIR}/atomic.c)
# The atomic file write (atomic.h) on its own: the simulator links it too.
add_library(statomic STATIC atomic.c)
station_add_module(stationlib SOURCES ${station_sources} LIBS statomic surface calib reconstruct capture viewer
  PkgConfig::INIH PkgConfig::SQLITE PkgConfig::SYSTEMD PkgConfig::CJSON m)

add_executable(station main.c)
target_link_libraries(station PRIVATE stationlib)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/stationd.c)
  add_executable(stationd stationd.c)
  target_link_libraries(stationd PRIVATE stationlib)
endif()
