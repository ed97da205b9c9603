gainsched_add_test(policy_evaluation_test SOURCES policy_evaluation_test.cpp)
gainsched_add_test(constraint_study_test SOURCES constraint_study_test.cpp)
gainsched_add_test(constraint_overlay_test SOURCES constraint_overlay_test.cpp)
# The robustness statistics over sampled plants: built from the internal source it tests.
gainsched_add_test(robustness_test SOURCES robustness_test.cpp
  ${PROJECT_SOURCE_DIR}/core/src/study/robustness.cpp)
target_include_directories(robustness_test PRIVATE "${PROJECT_SOURCE_DIR}/core/src")
gainsched_add_test(robustness_study_test SOURCES robustness_study_test.cpp)
# run.optimal_bound over a sampled scenario: each rollout's bound is its drawn plant's.
gainsched_add_test(drawn_plant_bounds_test SOURCES drawn_plant_bounds_test.cpp)
# A sampled scenario's draws on 1 and 2 threads and in either order of the test scenarios.
gainsched_add_test(sampled_study_test SOURCES sampled_study_test.cpp)
