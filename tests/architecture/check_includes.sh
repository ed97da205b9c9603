#!/usr/bin/env bash
# The architecture rule: plugins (plants/, plugins/, optimizers/, examples/) see only the SDK
# headers (gainsched/...) and their own (a header beside the file, for a plugin of several files);
# the engine (core/) never includes a plugin; plugins never include each other. Prints every
# violation and fails if there is one.
set -euo pipefail
root=${1:?usage: check_includes.sh <source dir>}
cd "${root}"
status=0
while IFS= read -r -d '' file; do
  while IFS= read -r line; do
    header=$(sed -E 's/^#include "([^"]+)".*/\1/' <<<"${line}")
    if [[ "${header}" != gainsched/* && ( "${header}" == */* || ! -f "$(dirname "${file}")/${header}" ) ]]; then
      echo "${file}: includes \"${header}\": a plugin may include only the SDK (gainsched/...)"
      status=1
    fi
  done < <(grep -E '^#include "' "${file}" || true)
done < <(find plants plugins optimizers examples \( -name '*.cpp' -o -name '*.hpp' \) -print0)
if grep -rnE '#include "(plants|plugins|optimizers)/' core; then
  echo "core/ includes a plugin's source"
  status=1
fi
exit "${status}"
