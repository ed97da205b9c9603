# The optimal bound (`gainsched analyze optimal`) and the shooting solver it shares with nmpc.
gainsched_add_test(optimal_bound_test SOURCES optimal_bound_test.cpp)
# The Co-Simulation test FMU comes from tests/plants/fmu/models (added before tests/core).
gainsched_add_test(derivative_refusal_test SOURCES derivative_refusal_test.cpp)
target_compile_definitions(derivative_refusal_test PRIVATE
  GAINSCHED_TEST_FMU_DIR="${GAINSCHED_TEST_FMU_DIR}")
add_dependencies(derivative_refusal_test co_simulation_only_fmu)
gainsched_add_test(nonfinite_model_test SOURCES nonfinite_model_test.cpp)
# The stage-wise QP solver (stagewise_qp.hpp), for the real-time iteration to come.
gainsched_add_test(stagewise_qp_test SOURCES stagewise_qp_test.cpp)
# The real-time iteration (real_time_iteration.hpp) against Ipopt on a linear plant.
gainsched_add_test(real_time_iteration_test SOURCES real_time_iteration_test.cpp)
gainsched_add_test(shooting_constraints_test SOURCES shooting_constraints_test.cpp)
gainsched_add_test(constrained_bound_test SOURCES constrained_bound_test.cpp)
# The bound's steady-state starts on the Van de Vusse study (a local optimum beaten).
gainsched_add_test(bound_starts_test SOURCES bound_starts_test.cpp)
# The steady-state target and the LQR terminal weight of nmpc's terminal_cost.
gainsched_add_test(steady_state_target_test SOURCES steady_state_target_test.cpp)
# The exact Hessian's second-order sensitivities: built from the internal sources it tests.
gainsched_add_test(second_order_sensitivities_test SOURCES second_order_sensitivities_test.cpp
  ${PROJECT_SOURCE_DIR}/core/src/optimal_control/second_order_variational_system.cpp
  ${PROJECT_SOURCE_DIR}/core/src/optimal_control/variational_system.cpp
  ${PROJECT_SOURCE_DIR}/core/src/optimal_control/shooting_transcription.cpp)
target_include_directories(second_order_sensitivities_test PRIVATE
  "${PROJECT_SOURCE_DIR}/core/src")
