# gainsched_add_fmu(<name>
#     MODEL_DESCRIPTION <modelDescription.xml>
#     SOURCES <C sources...>
#     [MODEL_IDENTIFIER <id>]      the binary's name, binaries/<platform>/<id>.so (default <name>);
#                                  must equal the XML's modelIdentifier
#     [OUTPUT_DIRECTORY <dir>]     where <name>.fmu is written (default: the current binary dir)
#     [PLATFORM <folder>]          the binaries/ folder (default linux64, this platform's)
#     [DEFINITIONS <defs...>]      compile definitions of the sources
#     [NO_MODEL_DESCRIPTION])      leave modelDescription.xml out (a broken FMU, for tests)
#
# Compiles C sources implementing the FMI 2.0 functions into a shared library and packs it with
# the model description into a standard FMU: a zip holding modelDescription.xml and
# binaries/<platform>/<id>.so, built by `cmake -E tar --format=zip` (no zip tool needed). The
# target <name>_fmu (built by default) makes it; the path is in the target's FMU_FILE property.
# Shipped with the installed package, so an FMU written in C is built the same way outside the
# tree. Without a build type the model is compiled optimised, like gainsched_add_plugin's plugins.
# An FMU's sources are C (the FMI API is a C API).
if(NOT CMAKE_C_COMPILER_LOADED)
  enable_language(C)
endif()
# gainsched_optimise_without_build_type; installed next to this file.
include("${CMAKE_CURRENT_LIST_DIR}/GainschedPlugin.cmake")

function(gainsched_add_fmu name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "NO_MODEL_DESCRIPTION"
    "MODEL_DESCRIPTION;MODEL_IDENTIFIER;OUTPUT_DIRECTORY;PLATFORM" "SOURCES;DEFINITIONS")
  if(NOT arg_SOURCES)
    message(FATAL_ERROR "gainsched_add_fmu(${name}): SOURCES is empty")
  endif()
  if(NOT arg_MODEL_DESCRIPTION AND NOT arg_NO_MODEL_DESCRIPTION)
    message(FATAL_ERROR "gainsched_add_fmu(${name}): MODEL_DESCRIPTION is missing")
  endif()
  if(NOT arg_MODEL_IDENTIFIER)
    set(arg_MODEL_IDENTIFIER "${name}")
  endif()
  if(NOT arg_OUTPUT_DIRECTORY)
    set(arg_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
  endif()
  if(NOT arg_PLATFORM)
    set(arg_PLATFORM linux64)
  endif()
  set(staging "${CMAKE_CURRENT_BINARY_DIR}/${name}_fmu_contents")
  set(binary_dir "${staging}/binaries/${arg_PLATFORM}")
  set(library "${name}_fmu_binary")
  add_library(${library} MODULE ${arg_SOURCES})
  target_compile_definitions(${library} PRIVATE ${arg_DEFINITIONS})
  set_target_properties(${library} PROPERTIES
    PREFIX ""
    OUTPUT_NAME "${arg_MODEL_IDENTIFIER}"
    LIBRARY_OUTPUT_DIRECTORY "${binary_dir}"
    C_VISIBILITY_PRESET default)
  target_link_libraries(${library} PRIVATE m)
  gainsched_optimise_without_build_type(${library} C)
  # An FMU's binary is unloaded with its plant, after which libFuzzer would read its coverage
  # counters from unmapped memory: in gainsched's fuzz build (fuzz/FuzzFlags.cmake instruments
  # every target) it is built like the foreign model code it stands for, sanitized but without
  # coverage.
  if(GAINSCHED_FUZZ)
    target_compile_options(${library} PRIVATE -fno-sanitize=fuzzer-no-link)
  endif()

  set(fmu "${arg_OUTPUT_DIRECTORY}/${name}.fmu")
  set(contents "binaries")
  set(copy_description "")
  set(depends ${library})
  if(NOT arg_NO_MODEL_DESCRIPTION)
    get_filename_component(description "${arg_MODEL_DESCRIPTION}" ABSOLUTE)
    set(copy_description COMMAND ${CMAKE_COMMAND} -E copy "${description}"
                                 "${staging}/modelDescription.xml")
    list(PREPEND contents modelDescription.xml)
    list(APPEND depends "${description}")
  endif()
  add_custom_command(OUTPUT "${fmu}"
    COMMAND ${CMAKE_COMMAND} -E make_directory "${arg_OUTPUT_DIRECTORY}"
    ${copy_description}
    COMMAND ${CMAKE_COMMAND} -E tar cf "${fmu}" --format=zip ${contents}
    WORKING_DIRECTORY "${staging}"
    DEPENDS ${depends}
    COMMENT "Packing FMU ${name}.fmu"
    VERBATIM)
  add_custom_target(${name}_fmu ALL DEPENDS "${fmu}")
  set_target_properties(${name}_fmu PROPERTIES FMU_FILE "${fmu}")
endfunction()
