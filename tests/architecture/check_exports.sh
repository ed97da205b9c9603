#!/usr/bin/env bash
# libgainsched exports its two faces (the SDK and the engine API) and none of the engine's
# internals: no symbol of gs::detail (core/exported_symbols.map). Prints the leaks and fails.
set -euo pipefail
library=${1:?usage: check_exports.sh <libgainsched.so>}
exports=$(nm -DC --defined-only "${library}")
if ! grep -q ' gs::ClosedLoop::' <<<"${exports}"; then
  echo "${library}: exports no gs::ClosedLoop: not libgainsched?"
  exit 1
fi
if leaks=$(grep -E ' (.* )?gs::detail::' <<<"${exports}"); then
  echo "${library} exports the engine's internals:"
  echo "${leaks}"
  exit 1
fi
echo "${library}: $(wc -l <<<"${exports}") symbols, none of gs::detail"
