gainsched_add_plugin(nmpc KIND controller SOURCES nmpc_controller.cpp)
