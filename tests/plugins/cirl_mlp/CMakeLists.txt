gainsched_add_test(policy_controllers_test SOURCES policy_controllers_test.cpp)
# The reference's CIRL and pure-RL policies against its rollouts (tests/reference).
gainsched_add_test(golden_policy_test SOURCES golden_policy_test.cpp)
