# The Python package `gainsched` (docs/python.md): the pybind11 extension gainsched._gainsched
# and the pure-Python modules beside it, laid out in <build>/python/gainsched so that
# PYTHONPATH=<build>/python imports the build tree, and installed into
# GAINSCHED_PYTHON_INSTALL_DIR (default <prefix>/lib/python3.<minor>/site-packages).

set(python_sources
  src/module.cpp
  src/errors.cpp
  src/plant_bindings.cpp
  src/controllers.cpp
  src/experiment_bindings.cpp
  src/study_bindings.cpp
  src/design_bindings.cpp
  src/environment_bindings.cpp
  src/linear_analysis_bindings.cpp
  src/estimation_bindings.cpp)
pybind11_add_module(gainsched_python MODULE NO_EXTRAS ${python_sources})
set(python_package_dir "${PROJECT_BINARY_DIR}/python/gainsched")
set_target_properties(gainsched_python PROPERTIES
  OUTPUT_NAME _gainsched
  LIBRARY_OUTPUT_DIRECTORY "${python_package_dir}"
  # From <dir>/gainsched/ to the library: build/lib, or <prefix>/lib three levels up from
  # <prefix>/lib/python3.X/site-packages/gainsched.
  BUILD_RPATH "${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}"
  INSTALL_RPATH "$ORIGIN/../../..")
target_link_libraries(gainsched_python PRIVATE gainsched::gainsched gainsched::warnings fmt::fmt)
target_include_directories(gainsched_python PRIVATE src)
# The plugins an experiment loads are found next to libgainsched: build them with the module.
get_property(python_plugins GLOBAL PROPERTY GAINSCHED_PLUGIN_TARGETS)
if(python_plugins)
  add_dependencies(gainsched_python ${python_plugins})
endif()

file(GLOB python_modules CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/gainsched/*.py")
set(python_copies "")
foreach(module IN LISTS python_modules)
  get_filename_component(module_name "${module}" NAME)
  add_custom_command(OUTPUT "${python_package_dir}/${module_name}"
    COMMAND ${CMAKE_COMMAND} -E copy_if_different "${module}" "${python_package_dir}/${module_name}"
    DEPENDS "${module}")
  list(APPEND python_copies "${python_package_dir}/${module_name}")
endforeach()
add_custom_target(gainsched_python_package ALL DEPENDS ${python_copies})
add_dependencies(gainsched_python gainsched_python_package)

set(GAINSCHED_PYTHON_INSTALL_DIR
    "${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages"
    CACHE STRING "Where `cmake --install` puts the gainsched Python package (relative: to the prefix)")
install(TARGETS gainsched_python LIBRARY DESTINATION "${GAINSCHED_PYTHON_INSTALL_DIR}/gainsched")
install(FILES ${python_modules} DESTINATION "${GAINSCHED_PYTHON_INSTALL_DIR}/gainsched")

# `cmake --build build --target bench_python`: bench/python_env_step.py (docs/performance.md).
add_custom_target(bench_python
  COMMAND ${CMAKE_COMMAND} -E env "PYTHONPATH=${PROJECT_BINARY_DIR}/python"
          "${Python3_EXECUTABLE}" "${PROJECT_SOURCE_DIR}/bench/python_env_step.py"
  DEPENDS gainsched_python
  USES_TERMINAL)
