# The rules that build gainsched plugins, for this tree and, installed, for projects outside it.
include_guard(GLOBAL)

# gainsched_optimise_without_build_type(<target> <C|CXX>)
#
# A project that sets no build type (no CMAKE_BUILD_TYPE, single-configuration generator) would
# compile <target> without optimisation, and training and simulation spend their time in plugins
# and models: such a target gets the <C|CXX> flags of the SDK's own build type instead
# (GAINSCHED_BUILD_TYPE, set by the installed package; Release otherwise), so
# `cmake -S . -B build` gives a plugin or an FMU as fast as the shipped ones. An explicit build
# type, even Debug, is left alone. Used by gainsched_add_plugin and gainsched_add_fmu.
function(gainsched_optimise_without_build_type target language)
  if(CMAKE_BUILD_TYPE OR CMAKE_CONFIGURATION_TYPES)
    return()
  endif()
  set(sdk_build_type "${GAINSCHED_BUILD_TYPE}")
  if(NOT sdk_build_type)
    set(sdk_build_type Release)
  endif()
  string(TOUPPER "${sdk_build_type}" sdk_build_type)
  separate_arguments(sdk_flags UNIX_COMMAND "${CMAKE_${language}_FLAGS_${sdk_build_type}}")
  target_compile_options(${target} PRIVATE ${sdk_flags})
endfunction()

# gainsched_add_plugin(<name> KIND <plant|controller|optimizer|estimator> SOURCES <files...>)
#
# Builds a gainsched plugin: a MODULE library named gainsched-<kind>-<name>.so, which is the file
# name the plugin loader looks for when it is asked for <name>. Shipped with the installed package,
# so plugins written outside this tree are built exactly like the ones inside it.
# Without a build type the plugin is compiled optimised (gainsched_optimise_without_build_type).
function(gainsched_add_plugin name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "KIND" "SOURCES")
  if(NOT arg_KIND MATCHES "^(plant|controller|optimizer|estimator)$")
    message(FATAL_ERROR "gainsched_add_plugin(${name}): KIND must be plant, controller, optimizer or estimator, got '${arg_KIND}'")
  endif()
  if(NOT arg_SOURCES)
    message(FATAL_ERROR "gainsched_add_plugin(${name}): SOURCES is empty")
  endif()
  set(target "gainsched_${arg_KIND}_${name}")
  add_library(${target} MODULE ${arg_SOURCES})
  target_link_libraries(${target} PRIVATE gainsched::gainsched)
  # The project's own warnings inside the gainsched tree only (gainsched_warnings is not an
  # imported target): a plugin built against the installed SDK gets the flags it asks for.
  if(TARGET gainsched_warnings)
    target_link_libraries(${target} PRIVATE gainsched::warnings)
  endif()
  gainsched_optimise_without_build_type(${target} CXX)
  set_target_properties(${target} PROPERTIES
    PREFIX ""
    OUTPUT_NAME "gainsched-${arg_KIND}-${name}"
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  if(DEFINED GAINSCHED_PLUGIN_BUILD_DIR)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${GAINSCHED_PLUGIN_BUILD_DIR}")
  endif()
  include(GNUInstallDirs)
  install(TARGETS ${target} LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}/gainsched/plugins")
  set_property(GLOBAL APPEND PROPERTY GAINSCHED_PLUGIN_TARGETS ${target})
  # So that the caller can link more libraries to the plugin it just declared.
  set(GAINSCHED_LAST_PLUGIN_TARGET ${target} PARENT_SCOPE)
endfunction()
