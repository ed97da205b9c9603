# The distributed (MPI) runs of docs/distributed.md: `mpirun -n 3` gives the files of one process.
# Without GAINSCHED_MPI every test reports itself skipped (GTEST_SKIP), so the plain build needs
# no MPI. Not gainsched_add_test: the tests need mpirun's root permission in their environment
# (CI runs as root, and Open MPI refuses root without it).
add_executable(distributed_test distributed_test.cpp)
target_link_libraries(distributed_test PRIVATE gainsched::warnings GTest::gtest GTest::gmock
                                               GTest::gtest_main)
target_link_libraries(distributed_test PRIVATE nlohmann_json::nlohmann_json)
set(mpiexec "")
if(GAINSCHED_MPI)
  set(mpiexec "${MPIEXEC_EXECUTABLE}")
endif()
target_compile_definitions(distributed_test PRIVATE
  GAINSCHED_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GAINSCHED_CLI="$<TARGET_FILE:gainsched_cli>"
  GAINSCHED_MPIEXEC="${mpiexec}"
  GAINSCHED_TEST_PLUGIN_DIR="${GAINSCHED_TEST_PLUGIN_DIR}")
target_include_directories(distributed_test PRIVATE "${PROJECT_SOURCE_DIR}/tests/support")
get_property(plugins GLOBAL PROPERTY GAINSCHED_PLUGIN_TARGETS)
add_dependencies(distributed_test gainsched_cli ${plugins} test_plugin_faulty_node_plant)
# One ctest entry for the whole executable: gtest_discover_tests cannot pass a list-valued
# ENVIRONMENT through to the tests it discovers.
add_test(NAME distributed_test COMMAND distributed_test)
set_tests_properties(distributed_test PROPERTIES
  ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1"
  # Built without MPI, every test is a GTEST_SKIP: ctest reports the entry skipped.
  SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]"
  # A distributed run that hangs instead of failing is a failure, not a stuck CI job.
  TIMEOUT 300)
