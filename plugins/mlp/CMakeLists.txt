gainsched_add_plugin(mlp KIND controller SOURCES mlp_controller.cpp)
