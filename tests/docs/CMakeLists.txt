# The docs test (label `docs`): every fenced block of README.md and docs/*.md checked against this
# build (check_docs.py, one ctest test per page so that `ctest -j` runs pages in parallel), the
# settings tables of the docs against the keys the code's allow_only() calls accept
# (check_settings_tables.py with settings_keys), and both checkers' self-tests on the broken
# pages of fixtures/, which must fail with exactly the errors given.
# python3 and python3-yaml come with scripts/install-deps.sh.
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter)

add_executable(settings_keys settings_keys.cpp)
target_link_libraries(settings_keys PRIVATE gainsched::gainsched gainsched::warnings fmt::fmt)
get_property(docs_plugins GLOBAL PROPERTY GAINSCHED_PLUGIN_TARGETS)
add_dependencies(settings_keys gainsched_cli ${docs_plugins})

set(check_docs "${CMAKE_CURRENT_SOURCE_DIR}/check_docs.py")
set(check_tables "${CMAKE_CURRENT_SOURCE_DIR}/check_settings_tables.py")
set(fixtures "${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
set(docs_args --source "${PROJECT_SOURCE_DIR}" --build "${PROJECT_BINARY_DIR}")

file(GLOB docs_pages RELATIVE "${PROJECT_SOURCE_DIR}" CONFIGURE_DEPENDS
     "${PROJECT_SOURCE_DIR}/README.md" "${PROJECT_SOURCE_DIR}/docs/*.md")
# Under the sanitizers (the fuzz build, scripts/sanitizer-build.sh) NMPC runs 20 to 30 times
# slower than in Release: docs.mpc, 26 s in Release, passed 600 s there (CI replica, 22 December
# 2026). The bound still ends a hung page well inside the step's 45 minutes.
if(GAINSCHED_FUZZ)
  set(docs_page_timeout 1800)
else()
  set(docs_page_timeout 600)
endif()
foreach(page IN LISTS docs_pages)
  get_filename_component(page_name "${page}" NAME_WE)
  add_test(NAME docs.${page_name} COMMAND Python3::Interpreter "${check_docs}" ${docs_args} "${page}")
  # COST: `ctest -j` starts the costliest tests first. A page runs whole commands (docs.mpc runs
  # NMPC over a scenario: minutes under the sanitizers), so the pages start before the unit tests
  # instead of trailing at the end of a fresh build's run, which has no timings yet.
  set_tests_properties(docs.${page_name} PROPERTIES LABELS docs TIMEOUT ${docs_page_timeout}
                                                    COST 100)
endforeach()

add_test(NAME docs.settings_tables
         COMMAND Python3::Interpreter "${check_tables}" --source "${PROJECT_SOURCE_DIR}"
                 --settings-keys "$<TARGET_FILE:settings_keys>")

# Self-tests: each broken block of the fixture page must give its error, and nothing else.
add_test(NAME docs.selftest.blocks
         COMMAND Python3::Interpreter "${check_docs}" ${docs_args} "${fixtures}/broken_blocks.md"
                 --expect-error "broken_blocks.md:[0-9]+: an unmarked shell block"
                 --expect-error "broken_blocks.md:[0-9]+: a fenced block without an info string"
                 --expect-error "broken_blocks.md:[0-9]+: sh run: exited with status 3"
                 --expect-error "broken_blocks.md:[0-9]+: text output: differs .* token [0-9]+: expected '1.864992433,', the command printed '1.863992433,' \\(relative difference 0.000536 > tolerance 1e-06\\)"
                 --expect-error "broken_blocks.md:[0-9]+: text output: differs .* 'extra' .* missing"
                 --expect-error "broken_blocks.md:[0-9]+: a 'text output' block must come right after"
                 --expect-error "broken_blocks.md:[0-9]+: yaml: `gainsched validate` refuses it .*loop.dtt: unknown key 'dtt'; did you mean 'dt'"
                 --expect-error "broken_blocks.md:[0-9]+: yaml fragment=examples/first_order/dead_time.yaml: `gainsched validate` refuses it .*loop.noise.scael: unknown key 'scael'; did you mean 'scale'"
                 --expect-error "broken_blocks.md:[0-9]+: cpp: does not compile .*broken_blocks.md:[0-9]+:.*error: .*units"
                 --expect-error "broken_blocks.md:[0-9]+: 'sh skip:' needs a reason"
                 --expect-error "broken_blocks.md:[0-9]+: 'sh run needs=cuda': expected 'sh run' or 'sh run needs=<mpi\\|python>'")
add_test(NAME docs.selftest.settings_tables
         COMMAND Python3::Interpreter "${check_tables}" --source "${PROJECT_SOURCE_DIR}"
                 --settings-keys "$<TARGET_FILE:settings_keys>" --tables "${fixtures}/broken_tables.md"
                 --paths loop simulate
                 --expect-error "broken_tables.md:[0-9]+ \\(table under '`loop`'\\): lists `dt_max` under `loop`, which the code does not accept"
                 --expect-error "broken_tables.md:[0-9]+ \\(table under '`loop`'\\): does not list `controlled`, which the code accepts under `loop`"
                 --expect-error "broken_tables.md:[0-9]+ \\(table under '`simulate`'\\): lists `seeds` under `simulate`, which the code does not accept"
                 --expect-error "broken_tables.md:[0-9]+ \\(table under '`simulate`'\\): does not list `seed`, which the code accepts under `simulate`"
                 --expect-error "broken_tables.md:[0-9]+ \\(table under 'Wrong'\\): a settings table the check does not know")
# The files docs/architecture.md names exist (check_paths.py), and its self-test on a page
# naming gone ones.
set(check_paths "${CMAKE_CURRENT_SOURCE_DIR}/check_paths.py")
add_test(NAME docs.paths COMMAND Python3::Interpreter "${check_paths}" --source "${PROJECT_SOURCE_DIR}"
                                 docs/architecture.md)
add_test(NAME docs.selftest.paths
         COMMAND Python3::Interpreter "${check_paths}" --source "${PROJECT_SOURCE_DIR}"
                 tests/docs/fixtures/broken_paths.md
                 --expect-error "broken_paths.md:[0-9]+: names `core/src/loop/vanished_loop.cpp`"
                 --expect-error "broken_paths.md:[0-9]+: names `gone_header.hpp`"
                 --expect-error "broken_paths.md:[0-9]+: names `core/removed/`"
                 --expect-error "broken_paths.md:[0-9]+: the row of `loop/` names `the_lost_file`")
set_tests_properties(docs.settings_tables docs.selftest.blocks docs.selftest.settings_tables
                     docs.paths docs.selftest.paths PROPERTIES LABELS docs TIMEOUT 600)
