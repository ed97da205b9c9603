# The one place that decides compiler warnings; every target of the project links it, and so do
# plugins built against the installed SDK (gainsched::warnings). -Werror is the project's own
# choice (BUILD_INTERFACE): a user's plugin gets the warnings, not a build that fails on them.
add_library(gainsched_warnings INTERFACE)
add_library(gainsched::warnings ALIAS gainsched_warnings)
set_target_properties(gainsched_warnings PROPERTIES EXPORT_NAME warnings)
target_compile_options(gainsched_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                 $<BUILD_INTERFACE:$<$<BOOL:${GAINSCHED_WARNINGS_AS_ERRORS}>:-Werror>>>)
