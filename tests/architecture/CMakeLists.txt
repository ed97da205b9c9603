# The include rule on the tree, and its self-test: the broken tree of fixtures/ must give exactly
# the violations of broken_tree.expected (and fail).
add_test(NAME architecture_include_rule
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/check_includes.sh" "${PROJECT_SOURCE_DIR}")
add_test(NAME architecture.selftest.include_rule
         COMMAND bash -c "out=$(bash \"$0\" \"$1\") && { echo 'the broken tree passed'; exit 1; }; diff <(printf '%s\\n' \"$out\") \"$2\""
                 "${CMAKE_CURRENT_SOURCE_DIR}/check_includes.sh"
                 "${CMAKE_CURRENT_SOURCE_DIR}/fixtures/broken_tree"
                 "${CMAKE_CURRENT_SOURCE_DIR}/fixtures/broken_tree.expected")
add_test(NAME architecture.exported_symbols
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/check_exports.sh" "$<TARGET_FILE:gainsched>")
