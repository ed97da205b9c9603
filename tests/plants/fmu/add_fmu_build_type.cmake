# gainsched_add_fmu() compiles the model optimised when the project sets no build type, as
# gainsched_add_plugin() does (issue 23): configures a one-FMU project without
# CMAKE_BUILD_TYPE and checks the model's compile command. Run with -P; SOURCE_DIR, WORK_DIR.
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}/project")
file(WRITE "${WORK_DIR}/project/CMakeLists.txt" "
cmake_minimum_required(VERSION 3.20)
project(one_fmu C)
include(\"${SOURCE_DIR}/cmake/GainschedFmu.cmake\")
gainsched_add_fmu(cstr MODEL_DESCRIPTION \"${SOURCE_DIR}/examples/fmu_plant/cstr/modelDescription.xml\"
                  SOURCES \"${SOURCE_DIR}/examples/fmu_plant/cstr/cstr.c\")
")
foreach(build_type "" Debug)
  execute_process(
    COMMAND "${CMAKE_COMMAND}" -S "${WORK_DIR}/project" -B "${WORK_DIR}/build${build_type}"
            -G Ninja -DCMAKE_EXPORT_COMPILE_COMMANDS=ON "-DCMAKE_BUILD_TYPE=${build_type}"
    RESULT_VARIABLE status OUTPUT_VARIABLE output ERROR_VARIABLE output)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "configuring the one-FMU project failed:\n${output}")
  endif()
  file(READ "${WORK_DIR}/build${build_type}/compile_commands.json" commands)
  if(build_type STREQUAL "" AND NOT commands MATCHES " -O[23] ")
    message(FATAL_ERROR "without a build type the model is not optimised:\n${commands}")
  endif()
  if(build_type STREQUAL "Debug" AND commands MATCHES " -O[23] ")
    message(FATAL_ERROR "an explicit Debug build type is not kept:\n${commands}")
  endif()
endforeach()
file(REMOVE_RECURSE "${WORK_DIR}")
message(STATUS "gainsched_add_fmu: optimised without a build type, Debug kept")
