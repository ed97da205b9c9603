# libFuzzer targets (clang, GAINSCHED_FUZZ=ON); scripts/fuzz.sh builds and runs them.
#
#   fuzz_experiment   bytes as an experiment file (gs::Experiment::parse)
#   fuzz_policy       bytes as a policy JSON file, loaded into the cirl, mlp and pid controllers
#
# Seed corpora are copied from the shipped examples into <build>/fuzz/seeds/<target>/ at
# configure time, with the hand-written seeds of fuzz/seeds/ and the inputs that once failed,
# fuzz/regressions/<kind>/ (each also a test of the suite:
# tests/core/experiment/fuzz_regressions_test.cpp and config_loading_test.cpp).

get_property(gainsched_plugins GLOBAL PROPERTY GAINSCHED_PLUGIN_TARGETS)

# The shipped experiments fuzz_policy builds its controllers from.
set(GAINSCHED_FUZZ_EXPERIMENTS
  "${PROJECT_SOURCE_DIR}/examples/cstr_paper/setpoint_tracking.yaml"
  "${PROJECT_SOURCE_DIR}/examples/cstr_paper/static_pid.yaml"
  "${PROJECT_SOURCE_DIR}/examples/cstr_paper/cirl_disturbance.yaml"
  "${PROJECT_SOURCE_DIR}/examples/cstr_paper/pure_rl_disturbance.yaml")
list(JOIN GAINSCHED_FUZZ_EXPERIMENTS ":" fuzz_experiments)

foreach(target fuzz_experiment fuzz_policy)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE gainsched::gainsched gainsched::warnings fmt::fmt)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${target} PRIVATE GAINSCHED_FUZZ_EXPERIMENTS="${fuzz_experiments}"
                                               GAINSCHED_PLUGIN_BUILD_DIR="${GAINSCHED_PLUGIN_BUILD_DIR}")
  target_link_libraries(${target} PRIVATE ${CMAKE_DL_LIBS})
  # The plugins are loaded at run time from the build tree: build them with the target, and the
  # shipped FMU that examples/fmu_plant's experiments name.
  add_dependencies(${target} ${gainsched_plugins} cstr_fmu)
endforeach()

# Seed corpora: every shipped experiment (and the preset) for the loader, every shipped policy
# (and the pid's parameter format) for the policy loader.
set(seed_dir "${CMAKE_CURRENT_BINARY_DIR}/seeds")
file(REMOVE_RECURSE "${seed_dir}")
file(GLOB_RECURSE experiment_seeds CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/examples/*.yaml")
list(APPEND experiment_seeds "${PROJECT_SOURCE_DIR}/core/presets/paper.yaml")
file(GLOB extra_experiment_seeds CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/seeds/*.yaml"
     "${CMAKE_CURRENT_SOURCE_DIR}/regressions/experiment/*")
file(GLOB policy_seeds CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/examples/cstr_paper/policies/*.json"
     "${CMAKE_CURRENT_SOURCE_DIR}/seeds/*.json" "${CMAKE_CURRENT_SOURCE_DIR}/regressions/policy/*")
foreach(kind experiment policy)
  file(MAKE_DIRECTORY "${seed_dir}/${kind}")
endforeach()
foreach(seed IN LISTS experiment_seeds extra_experiment_seeds)
  # Flatten the path into the file name: examples/cstr_paper/x.yaml -> examples_cstr_paper_x.yaml
  file(RELATIVE_PATH name "${PROJECT_SOURCE_DIR}" "${seed}")
  string(REPLACE "/" "_" name "${name}")
  configure_file("${seed}" "${seed_dir}/experiment/${name}" COPYONLY)
endforeach()
foreach(seed IN LISTS policy_seeds)
  file(RELATIVE_PATH name "${PROJECT_SOURCE_DIR}" "${seed}")
  string(REPLACE "/" "_" name "${name}")
  configure_file("${seed}" "${seed_dir}/policy/${name}" COPYONLY)
endforeach()
