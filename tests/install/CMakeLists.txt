# End-to-end check of the installed SDK: install this build into a scratch prefix, build the
# out-of-tree plant of examples/custom_plant against it, run it through the installed CLI, and
# run the installed plant conformance kit over it from a project outside the tree
# (conformance_consumer/).
add_test(NAME install_and_build_custom_plant
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/install_and_build_custom_plant.sh"
          "${PROJECT_BINARY_DIR}" "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/work")
set_tests_properties(install_and_build_custom_plant PROPERTIES
  LABELS install
  TIMEOUT 900
  # The same CMake, compiler, flags (sanitizers) and compiler launcher as this build, for the
  # nested configures.
  ENVIRONMENT "GAINSCHED_CMAKE=${CMAKE_COMMAND};GAINSCHED_CTEST=${CMAKE_CTEST_COMMAND};GAINSCHED_CXX=${CMAKE_CXX_COMPILER};GAINSCHED_CXX_FLAGS=${CMAKE_CXX_FLAGS};GAINSCHED_EXE_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS};GAINSCHED_CXX_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}")
