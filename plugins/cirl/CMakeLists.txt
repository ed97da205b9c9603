gainsched_add_plugin(cirl KIND controller SOURCES cirl_controller.cpp)
