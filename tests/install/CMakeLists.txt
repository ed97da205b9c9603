# End-to-end check of the installed SDK: install this build into a scratch prefix, build the
# out-of-tree plant of examples/custom_plant against it, run it through the installed CLI, and
# run the installed plant conformance kit over it from a project outside the tree
# (conformance_consumer/).
add_test(NAME install_and_build_custom_plant
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/install_and_build_custom_plant.sh"
          "${PROJECT_BINARY_DIR}" "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/work")
# The sanitizer build (GAINSCHED_FUZZ, fuzz/FuzzFlags.cmake) adds its flags outside CMAKE_CXX_FLAGS.
string(STRIP "${CMAKE_CXX_FLAGS} ${GAINSCHED_SANITIZER_CXX_FLAGS}" consumer_cxx_flags)
string(STRIP "${CMAKE_EXE_LINKER_FLAGS} ${GAINSCHED_SANITIZER_LINK_FLAGS}" consumer_link_flags)
set_tests_properties(install_and_build_custom_plant PROPERTIES
  LABELS install
  TIMEOUT 900
  # The same CMake, compiler, flags (sanitizers) and compiler launcher as this build, for the
  # nested configures.
  ENVIRONMENT "GAINSCHED_CMAKE=${CMAKE_COMMAND};GAINSCHED_CTEST=${CMAKE_CTEST_COMMAND};GAINSCHED_CXX=${CMAKE_CXX_COMPILER};GAINSCHED_CXX_FLAGS=${consumer_cxx_flags};GAINSCHED_EXE_LINKER_FLAGS=${consumer_link_flags};GAINSCHED_CXX_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}")
