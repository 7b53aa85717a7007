# The one place that includes OpenCV headers (C++ inside, C outside).
file(GLOB cv_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
station_add_module(stcv SOURCES ${cv_sources} LIBS ${OpenCV_LIBS} stdc++)
if(cv_sources)
  target_include_directories(stcv PRIVATE ${OpenCV_INCLUDE_DIRS})
endif()
