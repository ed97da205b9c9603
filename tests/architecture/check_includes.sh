#!/usr/bin/env bash
# The architecture rule (docs/architecture.md), checked on the tree at <source dir>:
#  1. plugins (plants/, plugins/, optimizers/, estimators/, examples/) include only the SDK (gainsched/...,
#     never gainsched/engine/...) and their own headers (beside the file, for a plugin of several
#     files); so they never include each other;
#  2. the SDK's headers (core/include/gainsched/ outside engine/) never include the engine's, so an
#     installed SDK stands alone;
#  3. the engine (core/) never includes a plugin's source.
# Prints every violation as "<file>: includes \"<header>\": <rule>" and fails if there is one.
set -euo pipefail
root=${1:?usage: check_includes.sh <source dir>}
cd "${root}"
status=0
violation() {
  echo "$1: includes \"$2\": $3"
  status=1
}
included_headers() { sed -nE 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"([^"]+)".*/\1/p' "$1"; }

while IFS= read -r -d '' file; do
  while IFS= read -r header; do
    if [[ "${header}" == gainsched/engine/* ]]; then
      violation "${file}" "${header}" "a plugin may include only the SDK, not the engine"
    elif [[ "${header}" != gainsched/* && ( "${header}" == */* || ! -f "$(dirname "${file}")/${header}" ) ]]; then
      violation "${file}" "${header}" "a plugin may include only the SDK (gainsched/...) and its own headers"
    fi
  done < <(included_headers "${file}")
done < <(find plants plugins optimizers estimators examples \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' \) -print0 2>/dev/null | sort -z)

if [[ -d core/include/gainsched ]]; then
  while IFS= read -r -d '' file; do
    while IFS= read -r header; do
      if [[ "${header}" == gainsched/engine/* ]]; then
        violation "${file}" "${header}" "an SDK header may include only the SDK"
      fi
    done < <(included_headers "${file}")
  done < <(find core/include/gainsched -path core/include/gainsched/engine -prune -o -name '*.hpp' -print0 | sort -z)
fi

while IFS= read -r -d '' file; do
  while IFS= read -r header; do
    if [[ "${header}" =~ (^|/)(plants|plugins|optimizers|estimators)/ ]]; then
      violation "${file}" "${header}" "the engine never includes a plugin's source"
    fi
  done < <(included_headers "${file}")
done < <(find core \( -name '*.cpp' -o -name '*.hpp' \) -print0 2>/dev/null | sort -z)
exit "${status}"
