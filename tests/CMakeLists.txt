find_package(GTest 1.12 REQUIRED)
include(GoogleTest)

# The reference data (a copy of ../shared/reference kept in the repository, see
# tests/reference/README.md); GAINSCHED_REFERENCE_DIR points the tests at another copy.
set(GAINSCHED_REFERENCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/reference" CACHE PATH
    "Folder holding the reference data (cirl-cstr/...)")

# gainsched_add_test(<name> SOURCES <files...>): one GoogleTest executable run through ctest.
function(gainsched_add_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "SOURCES")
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
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30)
endfunction()

add_subdirectory(integrators)
add_subdirectory(core)
add_subdirectory(plugins)
add_subdirectory(cli)
add_subdirectory(optimizers)
add_subdirectory(controllers)
add_subdirectory(plants)
add_subdirectory(fmu)
# After fmu: its tests use the test FMUs.
add_subdirectory(nmpc)
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/analysis/CMakeLists.txt")
  add_subdirectory(analysis)
endif()
add_subdirectory(design)
add_subdirectory(conformance)
add_subdirectory(distributed)
add_subdirectory(install)
add_subdirectory(python)
add_subdirectory(architecture)
add_subdirectory(docs)
