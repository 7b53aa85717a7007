file(GLOB viewer_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
station_add_module(viewer SOURCES ${viewer_sources} LIBS surface PkgConfig::GLFW PkgConfig::EPOXY PkgConfig::EGL PkgConfig::PNG m)
