# End-to-end check of the installed SDK: install this build into a scratch prefix, build the
# out-of-tree plant of examples/custom_plant against it, and run it through the installed CLI.
add_test(NAME install_and_build_custom_plant
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/install_and_build_custom_plant.sh"
          "${PROJECT_BINARY_DIR}" "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/work")
set_tests_properties(install_and_build_custom_plant PROPERTIES
  LABELS install
  TIMEOUT 900
  # The same CMake and compiler as this build, for the nested configure.
  ENVIRONMENT "GAINSCHED_CMAKE=${CMAKE_COMMAND};GAINSCHED_CXX=${CMAKE_CXX_COMPILER}")
