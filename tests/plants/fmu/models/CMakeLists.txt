# The FMUs of the fmu plant's tests, all built from the shipped CSTR (examples/fmu_plant/cstr):
# broken variants of its binary (compile definitions of cstr.c) and of its modelDescription.xml
# (text replaced at configure time), one per refusal. Written to GAINSCHED_TEST_FMU_DIR.
set(GAINSCHED_TEST_FMU_DIR "${CMAKE_CURRENT_BINARY_DIR}/fmus" CACHE INTERNAL "The test FMUs")
set(cstr_dir "${PROJECT_SOURCE_DIR}/examples/fmu_plant/cstr")
set(cstr_source "${cstr_dir}/cstr.c")
set(cstr_description "${cstr_dir}/modelDescription.xml")
file(READ "${cstr_description}" cstr_xml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${cstr_description}")

# gainsched_test_fmu(<name> [REPLACE <from> <to> [<from> <to>...]] [binary options of
# gainsched_add_fmu...]): the CSTR with each `from` replaced by its `to` in its XML.
function(gainsched_test_fmu name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "REPLACE;DEFINITIONS")
  set(xml "${cstr_xml}")
  list(LENGTH arg_REPLACE count)
  set(at 0)
  while(at LESS count)
    list(GET arg_REPLACE ${at} from)
    math(EXPR next "${at} + 1")
    list(GET arg_REPLACE ${next} to)
    string(FIND "${xml}" "${from}" found)
    if(found EQUAL -1)
      message(FATAL_ERROR "gainsched_test_fmu(${name}): '${from}' is not in ${cstr_description}")
    endif()
    string(REPLACE "${from}" "${to}" xml "${xml}")
    math(EXPR at "${at} + 2")
  endwhile()
  set(description "${CMAKE_CURRENT_BINARY_DIR}/${name}/modelDescription.xml")
  file(CONFIGURE OUTPUT "${description}" CONTENT "${xml}" @ONLY)
  gainsched_add_fmu(${name} MODEL_IDENTIFIER cstr MODEL_DESCRIPTION "${description}"
                    SOURCES "${cstr_source}" OUTPUT_DIRECTORY "${GAINSCHED_TEST_FMU_DIR}"
                    DEFINITIONS ${arg_DEFINITIONS} ${arg_UNPARSED_ARGUMENTS})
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

# Attributes that are no unsigned integers (pugixml would read each as 0): refused, naming them.
set(tc_attributes "name=\"Tc\" valueReference=\"10\"")
gainsched_test_fmu(no_value_reference REPLACE "${tc_attributes}" "name=\"Tc\"")
gainsched_test_fmu(negative_value_reference
  REPLACE "${tc_attributes}" "name=\"Tc\" valueReference=\"-1\"")
gainsched_test_fmu(text_value_reference
  REPLACE "${tc_attributes}" "name=\"Tc\" valueReference=\"two\"")
gainsched_test_fmu(text_event_indicators
  REPLACE "numberOfEventIndicators=\"0\"" "numberOfEventIndicators=\"two\"")
gainsched_test_fmu(negative_event_indicators
  REPLACE "numberOfEventIndicators=\"0\"" "numberOfEventIndicators=\"-1\"")
gainsched_test_fmu(text_derivative REPLACE "derivative=\"1\"" "derivative=\"one\"")
# Real attributes that strtod would have read: NaN, hexadecimal.
gainsched_test_fmu(nan_start REPLACE "<Real unit=\"K\" start=\"327.0\"/>" "<Real unit=\"K\" start=\"NaN\"/>")
gainsched_test_fmu(hex_start REPLACE "<Real unit=\"K\" start=\"327.0\"/>" "<Real unit=\"K\" start=\"0x147\"/>")
# A modelIdentifier that is a path: the binary would be loaded from outside the archive.
set(me_element "<ModelExchange modelIdentifier=\"cstr\"")
gainsched_test_fmu(model_identifier_up
  REPLACE "${me_element}" "<ModelExchange modelIdentifier=\"../../../../../../tmp/cstr\"")
gainsched_test_fmu(model_identifier_absolute
  REPLACE "${me_element}" "<ModelExchange modelIdentifier=\"/tmp/cstr\"")
# A state whose derivative <ModelStructure> lists twice.
gainsched_test_fmu(state_twice
  REPLACE "<Derivatives>" "<Derivatives><Unknown index=\"6\"/>")
# Model Exchange refusals of an FMU that also has a Co-Simulation interface, which would load it.
set(both_interfaces "${me_element} providesDirectionalDerivative=\"true\"/><CoSimulation modelIdentifier=\"cstr\"/")
gainsched_test_fmu(events_and_co_simulation
  REPLACE "numberOfEventIndicators=\"0\"" "numberOfEventIndicators=\"2\""
          "${me_element} providesDirectionalDerivative=\"true\"/" "${both_interfaces}")
gainsched_test_fmu(no_states_and_co_simulation
  REPLACE "<Derivatives>" "<Derivatives><!--" "</Derivatives>" "--></Derivatives>"
          "${me_element} providesDirectionalDerivative=\"true\"/" "${both_interfaces}")
# Co-Simulation FMUs whose fmi2DoStep fails: NaN outputs from t = 1 min, a crash in the second step.
set(me_only "<ModelExchange modelIdentifier=\"cstr\" providesDirectionalDerivative=\"true\"/>")
set(cs_only "<CoSimulation modelIdentifier=\"cstr\" canHandleVariableCommunicationStepSize=\"true\"/>")
gainsched_test_fmu(co_simulation_nan REPLACE "${me_only}" "${cs_only}" DEFINITIONS CSTR_FMU_NAN_AFTER=1.0)
gainsched_test_fmu(co_simulation_crash REPLACE "${me_only}" "${cs_only}"
                   DEFINITIONS CSTR_FMU_CRASH_IN_DO_STEP)
# An FMU that finds its folder through fmuResourceLocation, as FMUs reading resources/ do.
gainsched_test_fmu(reads_resource_uri DEFINITIONS CSTR_FMU_CHECK_RESOURCES)
# The binary of the test with 50,000 more parameters (fmu_plant_test.cpp writes its XML): it
# ignores their value references.
gainsched_test_fmu(extra_parameters DEFINITIONS CSTR_FMU_EXTRA_PARAMETERS)
# FMUs that refuse a fixed parameter set after initialisation, as FMI 2.0 lets them: drawn
# parameters must reach them before fmi2EnterInitializationMode (Model Exchange and
# Co-Simulation).
gainsched_test_fmu(strict_fixed DEFINITIONS CSTR_FMU_STRICT_FIXED)
gainsched_test_fmu(strict_fixed_co_simulation REPLACE "${me_only}" "${cs_only}"
                   DEFINITIONS CSTR_FMU_STRICT_FIXED)
