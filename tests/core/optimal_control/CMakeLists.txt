# The optimal-control room's unit tests (core/src/optimal_control/).
gainsched_add_test(stagewise_qp_test SOURCES stagewise_qp_test.cpp)
