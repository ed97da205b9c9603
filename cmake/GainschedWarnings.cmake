# The one place that decides compiler warnings; every target of the project links it.
add_library(gainsched_warnings INTERFACE)
add_library(gainsched::warnings ALIAS gainsched_warnings)
set_target_properties(gainsched_warnings PROPERTIES EXPORT_NAME warnings)
target_compile_options(gainsched_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                 $<$<BOOL:${GAINSCHED_WARNINGS_AS_ERRORS}>:-Werror>>)
