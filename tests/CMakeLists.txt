# One folder per suite (tests/<module>/CMakeLists.txt), each owning its add_test
# lines; a suite folder is picked up as soon as it has a CMakeLists.txt.
file(GLOB suite_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT suite_dirs)
foreach(d ${suite_dirs})
  if(IS_DIRECTORY ${d} AND EXISTS ${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
