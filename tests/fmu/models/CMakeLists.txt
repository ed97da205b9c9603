# The FMUs of the fmu plant's tests, all built from the shipped CSTR (examples/fmu_plant/cstr):
# broken variants of its binary (compile definitions of cstr.c) and of its modelDescription.xml
# (text replaced at configure time), one per refusal. Written to GAINSCHED_TEST_FMU_DIR.
set(GAINSCHED_TEST_FMU_DIR "${CMAKE_CURRENT_BINARY_DIR}/fmus" CACHE INTERNAL "The test FMUs")
set(cstr_dir "${PROJECT_SOURCE_DIR}/examples/fmu_plant/cstr")
set(cstr_source "${cstr_dir}/cstr.c")
set(cstr_description "${cstr_dir}/modelDescription.xml")
file(READ "${cstr_description}" cstr_xml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${cstr_description}")

# gainsched_test_fmu(<name> [REPLACE <from> <to>] [binary options of gainsched_add_fmu...]):
# the CSTR with `from` replaced by `to` in its XML.
function(gainsched_test_fmu name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "REPLACE")
  set(xml "${cstr_xml}")
  if(arg_REPLACE)
    list(GET arg_REPLACE 0 from)
    list(GET arg_REPLACE 1 to)
    string(FIND "${xml}" "${from}" at)
    if(at EQUAL -1)
      message(FATAL_ERROR "gainsched_test_fmu(${name}): '${from}' is not in ${cstr_description}")
    endif()
    string(REPLACE "${from}" "${to}" xml "${xml}")
  endif()
  set(description "${CMAKE_CURRENT_BINARY_DIR}/${name}/modelDescription.xml")
  file(CONFIGURE OUTPUT "${description}" CONTENT "${xml}" @ONLY)
  gainsched_add_fmu(${name} MODEL_IDENTIFIER cstr MODEL_DESCRIPTION "${description}"
                    SOURCES "${cstr_source}" OUTPUT_DIRECTORY "${GAINSCHED_TEST_FMU_DIR}"
                    ${arg_UNPARSED_ARGUMENTS})
endfunction()

gainsched_test_fmu(wrong_fmi_version REPLACE "fmiVersion=\"2.0\"" "fmiVersion=\"3.0\"")
gainsched_test_fmu(guid_mismatch DEFINITIONS "CSTR_FMU_GUID=\"{00000000-0000-0000-0000-000000000000}\"")
gainsched_test_fmu(windows_only PLATFORM win64)
gainsched_test_fmu(null_instance DEFINITIONS CSTR_FMU_NULL_INSTANCE)
# T starts at 327 K and the static PID's test run heats the reactor beyond 330 K.
gainsched_test_fmu(derivative_error DEFINITIONS CSTR_FMU_ERROR_ABOVE_T=330.0)
# The Co-Simulation FMU: the same binary (its fmi2DoStep), described as Co-Simulation only.
gainsched_test_fmu(co_simulation_only
  REPLACE "<ModelExchange modelIdentifier=\"cstr\" providesDirectionalDerivative=\"true\"/>"
          "<CoSimulation modelIdentifier=\"cstr\" canHandleVariableCommunicationStepSize=\"true\"/>")
gainsched_test_fmu(no_directional_derivatives
  REPLACE "providesDirectionalDerivative=\"true\"" "providesDirectionalDerivative=\"false\"")
gainsched_test_fmu(with_events
  REPLACE "numberOfEventIndicators=\"0\"" "numberOfEventIndicators=\"2\"")
gainsched_add_fmu(no_model_description MODEL_IDENTIFIER cstr SOURCES "${cstr_source}"
                  OUTPUT_DIRECTORY "${GAINSCHED_TEST_FMU_DIR}" NO_MODEL_DESCRIPTION)
file(WRITE "${GAINSCHED_TEST_FMU_DIR}/not_a_zip.fmu" "an FMU is a zip archive; this is text\n")
