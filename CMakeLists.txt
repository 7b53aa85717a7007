cmake_minimum_required(VERSION 3.25)
project(trunk_station VERSION 0.1.0 LANGUAGES C CXX)

# Trunk-surface acquisition station. See README.md and ../shared/SPEC.md.
# Every module folder is one static library with one public header; the
# source lists are globbed so that adding a file needs no edit here.

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(STATION_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(STATION_WERROR "Treat compiler warnings as errors" OFF)

add_compile_options(-Wall -Wextra)
add_compile_definitions(_POSIX_C_SOURCE=200809L _DEFAULT_SOURCE STATION_VERSION="${PROJECT_VERSION}")
if(STATION_WERROR)
  add_compile_options(-Werror)
endif()
if(STATION_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d)
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
pkg_check_modules(CJSON REQUIRED IMPORTED_TARGET libcjson)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)
pkg_check_modules(LIBCAMERA REQUIRED IMPORTED_TARGET libcamera)
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(SQLITE REQUIRED IMPORTED_TARGET sqlite3)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

# The source tree root is the include root: #include "surface/surface.h".
include_directories(${CMAKE_SOURCE_DIR})

set(STATION_SOURCE_DIR ${CMAKE_SOURCE_DIR})
set(STATION_SHARED_DIR ${CMAKE_SOURCE_DIR}/../shared CACHE PATH "The shared/ folder beside the project (thesis, real data)")

# station_add_module(NAME SOURCES ... LIBS ...): a static library, or an
# interface library while the module has no sources yet.
function(station_add_module name)
  cmake_parse_arguments(M "" "" "SOURCES;LIBS" ${ARGN})
  if(M_SOURCES)
    add_library(${name} STATIC ${M_SOURCES})
    target_link_libraries(${name} PUBLIC ${M_LIBS})
  else()
    add_library(${name} INTERFACE)
    target_link_libraries(${name} INTERFACE ${M_LIBS})
  endif()
endfunction()

enable_testing()

# Modules in dependency order (surface and cv first, station last).
foreach(dir surface cv calib reconstruct capture viewer fixtures station tests)
  if(EXISTS ${CMAKE_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
