# The one place that decides compiler warnings; every target of the project links it. Installed
# as gainsched::warnings for a user who asks for the project's warnings by linking it; nothing
# links it for them (gainsched_add_plugin and gainsched_add_plant_conformance_test only do inside
# this tree), so a plugin built against the SDK gets the flags its own project chose. -Werror
# stays the project's own choice (BUILD_INTERFACE): linking the installed target gives the
# warnings, not a build that fails on them.
add_library(gainsched_warnings INTERFACE)
add_library(gainsched::warnings ALIAS gainsched_warnings)
set_target_properties(gainsched_warnings PROPERTIES EXPORT_NAME warnings)
target_compile_options(gainsched_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                 $<BUILD_INTERFACE:$<$<BOOL:${GAINSCHED_WARNINGS_AS_ERRORS}>:-Werror>>>)
