gainsched_add_test(optimizers_test SOURCES optimizers_test.cpp)
# gainsched_add_test already waits for every plugin registered so far; say which ones this test
# loads in case tests/ is ever configured before optimizers/.
foreach(plugin pso de random_search pagmo)
  if(TARGET gainsched_optimizer_${plugin})
    add_dependencies(optimizers_test gainsched_optimizer_${plugin})
  endif()
endforeach()

gainsched_add_test(pagmo_checkpoint_test SOURCES pagmo_checkpoint_test.cpp)
if(TARGET gainsched_optimizer_pagmo)
  add_dependencies(pagmo_checkpoint_test gainsched_optimizer_pagmo)
endif()

gainsched_add_test(warm_start_test SOURCES warm_start_test.cpp)
foreach(plugin pso de random_search pagmo)
  if(TARGET gainsched_optimizer_${plugin})
    add_dependencies(warm_start_test gainsched_optimizer_${plugin})
  endif()
endforeach()
