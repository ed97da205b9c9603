#!/usr/bin/env bash
# Builds gainsched and runs every test.
#
#   scripts/test.sh              Release build in build/ (BUILD_DIR overrides), warnings are errors
#   scripts/test.sh --sanitize   RelWithDebInfo with ASan + UBSan in build-sanitize/
#
# Environment: BUILD_DIR (build folder), BUILD_TYPE (default Release), GAINSCHED_REFERENCE_DIR
# (the reference data; default tests/reference).
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

sanitize=0
for arg in "$@"; do
  case "${arg}" in
    --sanitize) sanitize=1 ;;
    -h | --help)
      sed -n '2,9p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
      exit 0
      ;;
    *)
      echo "test.sh: unknown argument '${arg}' (try --help)" >&2
      exit 2
      ;;
  esac
done

"${root}/scripts/install-deps.sh"

jobs=$(nproc 2>/dev/null || echo 2)

# Same flags as the `sanitize` preset of CMakePresets.json.
sanitizer_flags="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
cmake_args=(-G Ninja -DBUILD_TESTING=ON -DGAINSCHED_WARNINGS_AS_ERRORS=ON)
if ((sanitize)); then
  build_dir=${BUILD_DIR:-${root}/build-sanitize}
  cmake_args+=(
    -DCMAKE_BUILD_TYPE=RelWithDebInfo
    "-DCMAKE_CXX_FLAGS=${sanitizer_flags}"
    "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined"
    "-DCMAKE_SHARED_LINKER_FLAGS=-fsanitize=address,undefined"
    "-DCMAKE_MODULE_LINKER_FLAGS=-fsanitize=address,undefined"
  )
  # Report every error, with a stack, and fail the test on it.
  export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:strict_init_order=1}
  export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
else
  build_dir=${BUILD_DIR:-${root}/build}
  cmake_args+=("-DCMAKE_BUILD_TYPE=${BUILD_TYPE:-Release}")
fi

# The reference data lives in tests/reference; GAINSCHED_REFERENCE_DIR points at another copy.
if [[ -n "${GAINSCHED_REFERENCE_DIR:-}" ]]; then
  cmake_args+=("-DGAINSCHED_REFERENCE_DIR=$(cd "${GAINSCHED_REFERENCE_DIR}" && pwd)")
fi

set -x
cmake -S "${root}" -B "${build_dir}" "${cmake_args[@]}"
cmake --build "${build_dir}" --parallel "${jobs}"
ctest --test-dir "${build_dir}" --output-on-failure --no-tests=error -j"${jobs}"
