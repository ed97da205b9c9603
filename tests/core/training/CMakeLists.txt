gainsched_add_test(training_test SOURCES training_test.cpp TEST_PLUGINS)
gainsched_add_test(checkpoint_test SOURCES checkpoint_test.cpp TEST_PLUGINS)
gainsched_add_test(design_behaviour_cloning_test SOURCES behaviour_cloning_test.cpp)
gainsched_add_test(constraint_penalty_test SOURCES constraint_penalty_test.cpp)
# Domain randomisation (training.randomise): 1 vs 2 threads, off, refusals.
gainsched_add_test(domain_randomisation_test SOURCES domain_randomisation_test.cpp)
