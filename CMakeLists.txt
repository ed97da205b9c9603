cmake_minimum_required(VERSION 3.25)
project(gainsched VERSION 0.1.0 DESCRIPTION "Gain scheduling and control-informed RL for process plants"
        LANGUAGES CXX C)  # C: the FMUs built by gainsched_add_fmu (plants/fmu)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(CTest)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

option(GAINSCHED_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(GAINSCHED_FUZZ "Build libFuzzer targets (clang)" OFF)
option(GAINSCHED_MPI "Distributed training and runs over MPI (docs/distributed.md)" OFF)
if(GAINSCHED_FUZZ)
  # Sanitizers and coverage for every target, so this must come before any is declared.
  include(fuzz/FuzzFlags.cmake)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS filesystem)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

# Everything the build produces lands where the loader looks for it, so the build tree runs
# exactly like an installed tree: bin/, lib/ and lib/gainsched/plugins/.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
set(GAINSCHED_PLUGIN_SUBDIR "${CMAKE_INSTALL_LIBDIR}/gainsched/plugins")
set(GAINSCHED_PLUGIN_BUILD_DIR "${PROJECT_BINARY_DIR}/${GAINSCHED_PLUGIN_SUBDIR}")

include(GainschedWarnings)
include(GainschedPlugin)

add_subdirectory(core)
add_subdirectory(plants)
add_subdirectory(plugins)
add_subdirectory(optimizers)
add_subdirectory(estimators)

# The Python package (python/, docs/python.md), built against the system interpreter (Debian's,
# which has python3-numpy; a pyenv python3 first on PATH has not) unless Python3_EXECUTABLE says.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the gainsched module is for")
endif()
find_package(Python3 3.9 QUIET COMPONENTS Interpreter Development.Module NumPy)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG QUIET)
if(Python3_Development.Module_FOUND AND Python3_NumPy_FOUND AND pybind11_FOUND)
  set(gainsched_python_default ON)
else()
  set(gainsched_python_default OFF)
endif()
option(GAINSCHED_PYTHON "The gainsched Python module (needs pybind11, Python 3 headers, NumPy)"
       ${gainsched_python_default})
if(GAINSCHED_PYTHON)
  if(NOT gainsched_python_default)
    find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
    find_package(pybind11 2.6 CONFIG REQUIRED)
  endif()
  add_subdirectory(python)
endif()

if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

# Micro-benchmarks (bench/, Google Benchmark): on by default wherever the library is installed.
find_package(benchmark QUIET)
option(GAINSCHED_BUILD_BENCHMARKS "Build the benchmarks in bench/ (needs Google Benchmark)"
       ${benchmark_FOUND})
if(GAINSCHED_BUILD_BENCHMARKS)
  if(NOT benchmark_FOUND)
    find_package(benchmark REQUIRED)
  endif()
  add_subdirectory(bench)
endif()

if(GAINSCHED_FUZZ)
  add_subdirectory(fuzz)  # scripts/fuzz.sh
endif()

include(GainschedInstall)
