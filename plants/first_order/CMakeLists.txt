gainsched_add_plugin(first_order KIND plant SOURCES first_order.cpp)
