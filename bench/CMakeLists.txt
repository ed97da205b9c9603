# Benchmarks (issue 5): built with the project, never run by ctest. Timing is not testing: a
# loaded machine must not fail a build. docs/performance.md says how each figure was taken.

# The reference data the tests read (tests/CMakeLists.txt sets GAINSCHED_REFERENCE_DIR when the
# tests are built; the benchmarks read the same copy).
if(GAINSCHED_REFERENCE_DIR)
  set(bench_reference_dir "${GAINSCHED_REFERENCE_DIR}")
else()
  set(bench_reference_dir "${PROJECT_SOURCE_DIR}/tests/reference")
endif()

# gainsched_add_benchmark(<name> SOURCES <files...> [LIBRARIES <targets...>])
function(gainsched_add_benchmark name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "SOURCES;LIBRARIES")
  add_executable(${name} ${arg_SOURCES})
  target_link_libraries(${name} PRIVATE gainsched::gainsched gainsched::warnings fmt::fmt
                                        ${arg_LIBRARIES})
  target_compile_definitions(${name} PRIVATE
    GAINSCHED_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GAINSCHED_REFERENCE_DIR="${bench_reference_dir}"
    GAINSCHED_PLUGIN_DIR="${GAINSCHED_PLUGIN_BUILD_DIR}")
  # The reference data's reader is the tests' (tests/support/reference_table.hpp).
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}/tests/support")
  # The benchmarks load the CSTR and CIRL plugins from the build tree.
  get_property(plugins GLOBAL PROPERTY GAINSCHED_PLUGIN_TARGETS)
  if(plugins)
    add_dependencies(${name} ${plugins})
  endif()
endfunction()

gainsched_add_benchmark(gainsched_bench SOURCES micro_benchmarks.cpp LIBRARIES benchmark::benchmark)
gainsched_add_benchmark(gainsched_integrator_accuracy SOURCES integrator_accuracy.cpp)
gainsched_add_benchmark(gainsched_loading SOURCES loading.cpp)
# One NMPC step on the paper's CSTR (docs/performance.md#nmpc).
gainsched_add_benchmark(gainsched_nmpc_step SOURCES nmpc_step.cpp LIBRARIES benchmark::benchmark)
# The stage-wise QP solver at N = 20, n = 4, m = 2 (docs/mpc.md#the-stage-wise-qp-solver).
gainsched_add_benchmark(gainsched_stagewise_qp SOURCES stagewise_qp.cpp LIBRARIES benchmark::benchmark)
# The ekf estimator's cost per control interval on the paper's CSTR (docs/estimation.md#cost).
gainsched_add_benchmark(gainsched_ekf_update SOURCES ekf_update.cpp LIBRARIES benchmark::benchmark)
# A rollout on a drawn plant against the nominal one (docs/performance.md#robustness).
gainsched_add_benchmark(gainsched_rollout_drawing SOURCES rollout_drawing.cpp LIBRARIES benchmark::benchmark)
