# The plant conformance kit (core/include/gainsched/testing/plant_conformance.hpp), for CMake.
#
# gainsched_add_plant_conformance_test(<test>
#     PLUGIN <plugin name | plugin target | path to a .so>...
#     [NAME <name>]               the name to load a single PLUGIN by (default: from PLUGIN)
#     [SETTINGS <yaml>]           the plant's settings (default "{}")
#     [DIRECTORIES <dirs...>]     searched first by the loader
#     [OPTIONS <c++ designated initialisers>]  more gs::conformance::Options fields, in their
#                                 declaration order (C++20 refuses any other), e.g.
#                                 ".steps = 50, .dt = 0.1"
#     [NO_SETTINGS_CHECK])        the plant may accept unknown settings keys
#
# Builds the executable <test> that runs the typed suite over each plugin (one compile for all,
# the options applying to each), and registers the checks with ctest (gtest_discover_tests), named
# <test>/PlantConformance/<name>.<Check>. Each PLUGIN is, in this order: a plugin built by
# gainsched_add_plugin(<name> KIND plant) in this project (its target gainsched_plant_<name>), any
# other target, a path (containing '/' or ending in .so), or else a name looked up on the plugin
# search path (an installed plugin, GAINSCHED_PLUGIN_PATH, DIRECTORIES).
#
# GoogleTest is looked for on the first call only, so a project that never calls this does not
# need it; find_package(gainsched COMPONENTS conformance) looks for it up front.

# Creates gainsched::plant_conformance (the SDK, GoogleTest with its main, threads) once, and
# makes GTest's targets visible in the calling directory. Sets <found_var> in the caller.
function(gainsched_plant_conformance_dependencies found_var)
  find_package(GTest 1.12 QUIET)
  find_package(Threads QUIET)
  if(NOT TARGET GTest::gtest OR NOT TARGET GTest::gtest_main OR NOT TARGET Threads::Threads)
    set(${found_var} FALSE PARENT_SCOPE)
    return()
  endif()
  if(NOT TARGET gainsched::plant_conformance)
    add_library(gainsched::plant_conformance INTERFACE IMPORTED GLOBAL)
    set_target_properties(gainsched::plant_conformance PROPERTIES
      INTERFACE_LINK_LIBRARIES "gainsched::gainsched;GTest::gtest;GTest::gtest_main;Threads::Threads")
  endif()
  set(${found_var} TRUE PARENT_SCOPE)
endfunction()

function(gainsched_add_plant_conformance_test test)
  cmake_parse_arguments(PARSE_ARGV 1 arg "NO_SETTINGS_CHECK" "NAME;SETTINGS;OPTIONS"
                        "PLUGIN;DIRECTORIES")
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "gainsched_add_plant_conformance_test(${test}): unknown arguments "
                        "'${arg_UNPARSED_ARGUMENTS}'")
  endif()
  if(NOT arg_PLUGIN)
    message(FATAL_ERROR "gainsched_add_plant_conformance_test(${test}): PLUGIN is required "
                        "(a plugin name, a plugin target or a path to a .so)")
  endif()
  gainsched_plant_conformance_dependencies(found)
  if(NOT found)
    message(FATAL_ERROR "gainsched_add_plant_conformance_test(${test}): the conformance kit needs "
                        "GoogleTest >= 1.12 (Debian: googletest) and threads")
  endif()

  if(arg_NAME AND NOT arg_PLUGIN MATCHES "^[^;]+$")
    message(FATAL_ERROR "gainsched_add_plant_conformance_test(${test}): NAME needs a single PLUGIN")
  endif()
  set(directory_list "")
  foreach(directory IN LISTS arg_DIRECTORIES)
    get_filename_component(directory "${directory}" ABSOLUTE)
    string(APPEND directory_list "R\"gainsched(${directory})gainsched\", ")
  endforeach()
  set(settings "{}")
  if(DEFINED arg_SETTINGS)
    set(settings "${arg_SETTINGS}")
  endif()
  set(refuses true)
  if(arg_NO_SETTINGS_CHECK)
    set(refuses false)
  endif()
  set(more_options "")
  if(arg_OPTIONS)
    set(more_options ", ${arg_OPTIONS}")
  endif()

  # One traits struct per plugin; one executable instantiates the suite for all of them.
  set(traits "")
  set(types "")
  set(targets "")
  foreach(item IN LISTS arg_PLUGIN)
    set(target "")
    if(TARGET gainsched_plant_${item})
      set(target gainsched_plant_${item})
    elseif(TARGET ${item})
      set(target ${item})
    endif()
    set(name "${arg_NAME}")
    if(target)
      get_target_property(output_name ${target} OUTPUT_NAME)
      if(NOT name)
        if(output_name MATCHES "^gainsched-plant-(.+)$")
          set(name "${CMAKE_MATCH_1}")
        else()
          message(FATAL_ERROR "gainsched_add_plant_conformance_test(${test}): target ${target} is "
                              "not named gainsched-plant-<name> (build it with "
                              "gainsched_add_plugin, or give NAME)")
        endif()
      endif()
      set(plugin "$<TARGET_FILE:${target}>")
      list(APPEND targets ${target})
    elseif(item MATCHES "/|\\.so$")
      get_filename_component(plugin "${item}" ABSOLUTE)
    else()
      set(plugin "${item}")
    endif()
    # The struct's name shows in ctest's test names ("TypeParam = ...").
    if(name)
      string(MAKE_C_IDENTIFIER "plant_${name}" type)
    elseif(plugin MATCHES "gainsched-plant-([^/]+)\\.so$")
      string(MAKE_C_IDENTIFIER "plant_${CMAKE_MATCH_1}" type)
    else()
      string(MAKE_C_IDENTIFIER "plant_${item}" type)
    endif()
    string(APPEND traits "
struct ${type} {
  static std::string plugin() { return R\"gainsched(${plugin})gainsched\"; }
  static gs::conformance::Options options() {
    return {.plugin_directories = {${directory_list}},
            .name = R\"gainsched(${name})gainsched\",
            .settings = R\"gainsched(${settings})gainsched\",
            .refuses_unknown_settings = ${refuses}${more_options}};
  }
};")
    list(APPEND types "${type}")
  endforeach()
  list(JOIN types ", " types)
  string(MAKE_C_IDENTIFIER "${test}" prefix)

  set(source "${CMAKE_CURRENT_BINARY_DIR}/${test}.cpp")
  file(GENERATE OUTPUT "${source}" CONTENT "\
// Generated by gainsched_add_plant_conformance_test(${test}); edits are overwritten.
#define GAINSCHED_PLANT_CONFORMANCE_COUNT_ALLOCATIONS
#include \"gainsched/testing/plant_conformance.hpp\"

namespace {${traits}
}  // namespace

GAINSCHED_PLANT_CONFORMANCE(${prefix}, ${types});
")
  add_executable(${test} "${source}")
  target_link_libraries(${test} PRIVATE gainsched::plant_conformance)
  # The project's own warnings inside the gainsched tree only (gainsched_warnings is not an
  # imported target): a plugin built against the installed SDK gets the flags it asks for.
  if(TARGET gainsched_warnings)
    target_link_libraries(${test} PRIVATE gainsched::warnings)
  endif()
  if(targets)
    add_dependencies(${test} ${targets})
  endif()
  include(GoogleTest)
  gtest_discover_tests(${test} DISCOVERY_TIMEOUT 30)
endfunction()
