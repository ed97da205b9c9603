find_package(GTest 1.12 REQUIRED)
include(GoogleTest)

# The reference data (a copy of ../shared/reference kept in the repository, see
# tests/reference/README.md); GAINSCHED_REFERENCE_DIR points the tests at another copy.
set(GAINSCHED_REFERENCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/reference" CACHE PATH
    "Folder holding the reference data (cirl-cstr/...)")

# gainsched_add_test(<name> SOURCES <files...> [TEST_PLUGINS]): one GoogleTest executable run
# through ctest. TEST_PLUGINS: the test loads the plugins of tests/support/plugins (built first,
# their folders in GAINSCHED_TEST_PLUGIN_DIR and GAINSCHED_STATIC_THROW_PLUGIN_DIR).
function(gainsched_add_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "TEST_PLUGINS" "" "SOURCES")
  add_executable(${name} ${arg_SOURCES})
  target_link_libraries(${name} PRIVATE gainsched::gainsched gainsched::warnings fmt::fmt GTest::gtest
                                        GTest::gmock GTest::gtest_main)
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}/tests/support")
  target_compile_definitions(${name} PRIVATE
    GAINSCHED_REFERENCE_DIR="${GAINSCHED_REFERENCE_DIR}"
    GAINSCHED_PLUGIN_DIR="${GAINSCHED_PLUGIN_BUILD_DIR}"
    GAINSCHED_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GAINSCHED_CLI="$<TARGET_FILE:gainsched_cli>")
  # Tests load plugins and run the CLI from the build tree: build those first.
  get_property(plugins GLOBAL PROPERTY GAINSCHED_PLUGIN_TARGETS)
  add_dependencies(${name} gainsched_cli ${plugins})
  if(arg_TEST_PLUGINS)
    add_dependencies(${name} ${GAINSCHED_TEST_PLUGINS})
    target_compile_definitions(${name} PRIVATE
      GAINSCHED_TEST_PLUGIN_DIR="${GAINSCHED_TEST_PLUGIN_DIR}"
      GAINSCHED_STATIC_THROW_PLUGIN_DIR="${GAINSCHED_STATIC_THROW_PLUGIN_DIR}")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30)
endfunction()

# The folders mirror the source: core/<room>/ the engine's rooms (core/src/<room>) and the
# conformance kit (core/include/gainsched/testing), cli/ the command line (core/cli), plugins/ and
# plants/ one folder per plugin (plugins/<controller>, plants/<plant>), optimizers/ the optimizer
# plugins (most tests run all of them); support/ what tests share.
# First the test plugins and the plants (whose plants/fmu/models builds the test FMUs): later
# folders read the variables they set.
add_subdirectory(support/plugins)
add_subdirectory(plants)
add_subdirectory(core)
add_subdirectory(plugins)
add_subdirectory(optimizers)
add_subdirectory(estimators)
add_subdirectory(cli)
add_subdirectory(install)
add_subdirectory(python)
add_subdirectory(architecture)
add_subdirectory(docs)
