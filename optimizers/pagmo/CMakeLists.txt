# Optional: the project builds without pagmo2 (Debian: libpagmo-dev), only this plugin is skipped.
find_package(Pagmo CONFIG QUIET NAMES pagmo Pagmo)
if(NOT Pagmo_FOUND AND NOT pagmo_FOUND)
  message(STATUS "pagmo2 not found: the 'pagmo' optimizer plugin is not built")
  return()
endif()
gainsched_add_plugin(pagmo KIND optimizer SOURCES pagmo_bridge.cpp)
target_link_libraries(gainsched_optimizer_pagmo PRIVATE Pagmo::pagmo)
