gainsched_add_plugin(pid KIND controller SOURCES pid_controller.cpp)
