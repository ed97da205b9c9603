add_test(NAME architecture_include_rule
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/check_includes.sh" "${PROJECT_SOURCE_DIR}")
