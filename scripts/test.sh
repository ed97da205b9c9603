#!/usr/bin/env bash
# Builds gainsched and runs every test.
#
#   scripts/test.sh              Release build in build/ (BUILD_DIR overrides), warnings are errors
#   scripts/test.sh --sanitize   clang -O1, ASan + UBSan, in build-sanitize/ (scripts/sanitizer-build.sh;
#                                scripts/fuzz.sh builds its fuzz targets in the same build)
#   scripts/test.sh --tsan       RelWithDebInfo with ThreadSanitizer in build-tsan/, running the
#                                tests that run threads: training, checkpoints, the thread pool,
#                                the threaded policy evaluation of a study, NMPC clones on two
#                                threads, the conformance kit's concurrent-episodes check and
#                                every test whose name says Threads (TSAN_TESTS, a regex of
#                                suite names, replaces the selection)
#
# Environment: BUILD_DIR (build folder), BUILD_TYPE (default Release), GAINSCHED_REFERENCE_DIR
# (the reference data; default tests/reference).
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

sanitize=0
tsan=0
for arg in "$@"; do
  case "${arg}" in
    --sanitize) sanitize=1 ;;
    --tsan) tsan=1 ;;
    -h | --help)
      sed -n '2,15p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
      exit 0
      ;;
    *)
      echo "test.sh: unknown argument '${arg}' (try --help)" >&2
      exit 2
      ;;
  esac
done
if ((sanitize && tsan)); then
  echo "test.sh: --sanitize and --tsan need separate builds; run them one after the other" >&2
  exit 2
fi

# The sanitizer build is clang's (with its libFuzzer runtime, for the fuzz targets it also holds).
if ((sanitize)); then
  "${root}/scripts/install-deps.sh" --fuzz
else
  "${root}/scripts/install-deps.sh"
fi

jobs=$(nproc 2>/dev/null || echo 2)

cmake_args=(-G Ninja -DBUILD_TESTING=ON -DGAINSCHED_WARNINGS_AS_ERRORS=ON)
if ((sanitize)); then
  source "${root}/scripts/sanitizer-build.sh"
  build_dir=${BUILD_DIR:-${sanitize_build_dir}}
  cmake_args=("${sanitize_cmake_args[@]}")
  # Report every error, with a stack, and fail the test on it. intercept_tls_get_addr=0: LeakSanitizer
  # guesses the layout of a dlopen()ed library's thread-local block from its address, and on
  # glibc 2.36 the guess can be wrong, so that the leak check at exit crashes ("Tracer caught
  # signal 11", google/sanitizers#1322) depending on where the block landed; the FMU plugin's
  # thread_local slot made it happen in CI. Objects reachable only from such a block would then be
  # reported as leaks, never hidden.
  export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:strict_init_order=1:intercept_tls_get_addr=0}
  export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
elif ((tsan)); then
  # gcc's ThreadSanitizer (libtsan, from libgcc-12-dev). Only the tests that run threads are
  # worth its 5-15x slowdown: they alone are built and run.
  build_dir=${BUILD_DIR:-${root}/build-tsan}
  # -g1: line tables are all a report needs, and they compile faster than -g. -O2, not the ASan
  # build's -O1: gcc at -O1 warns maybe-uninitialized on std::optional where it is not.
  cmake_args+=(
    -DCMAKE_BUILD_TYPE=RelWithDebInfo
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG"
    "-DCMAKE_CXX_FLAGS=-fsanitize=thread -fno-omit-frame-pointer"
    "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread"
    "-DCMAKE_SHARED_LINKER_FLAGS=-fsanitize=thread"
    "-DCMAKE_MODULE_LINKER_FLAGS=-fsanitize=thread"
  )
  export TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1}
  # Whole suites that run threads, and every other test whose name says it runs threads
  # (...OnTwoThreads..., ...WhateverTheThreads): the convention keeps a new threaded test in this
  # step without an edit here. TSAN_TESTS (a suite regex) replaces both.
  tsan_suites=${TSAN_TESTS:-Training|ThreadPool|PolicyEvaluation|ConcurrentEpisodes|NmpcDeterminism}
  tsan_by_name=1
  [[ -n "${TSAN_TESTS:-}" ]] && tsan_by_name=0
else
  build_dir=${BUILD_DIR:-${root}/build}
  cmake_args+=("-DCMAKE_BUILD_TYPE=${BUILD_TYPE:-Release}")
fi

# The reference data lives in tests/reference; GAINSCHED_REFERENCE_DIR points at another copy.
if [[ -n "${GAINSCHED_REFERENCE_DIR:-}" ]]; then
  cmake_args+=("-DGAINSCHED_REFERENCE_DIR=$(cd "${GAINSCHED_REFERENCE_DIR}" && pwd)")
fi

# As in the ASan build (scripts/sanitizer-build.sh): no benchmarks, Python module or MPI.
if ((tsan)); then
  cmake_args+=(-DGAINSCHED_BUILD_BENCHMARKS=OFF -DGAINSCHED_PYTHON=OFF -DGAINSCHED_MPI=OFF)
elif ((!sanitize)); then
  cmake_args+=(-DGAINSCHED_MPI=ON)
fi

set -x
cmake -S "${root}" -B "${build_dir}" "${cmake_args[@]}"
if ((tsan)); then
  # The executables holding those tests (their plugins and the CLI come with them).
  # -z: a file is one record, so a TEST( whose name clang-format wrapped to the next line counts.
  tsan_file_pattern="TEST(_F|_P)?\((${tsan_suites})[A-Za-z]*,"
  tsan_tests=${tsan_suites}
  if ((tsan_by_name)); then
    tsan_file_pattern+="|TEST(_F|_P)?\([A-Za-z0-9_]+,[[:space:]]*[A-Za-z0-9_]*Threads"
    tsan_tests+="|\.[A-Za-z0-9_]*Threads"
  fi
  mapfile -t tsan_targets < <(grep -lzE "${tsan_file_pattern}" -r "${root}/tests" --include='*.cpp' |
                                xargs -n1 basename | sed 's/\.cpp$//' | sort -u)
  # The conformance kit's typed suite lives in its header; tests/plants instantiates it for
  # every shipped plant and tests/plants/fmu for the FMU plant
  # (ConcurrentEpisodesMatchSequentialOnes is its thread-safety check), and the kit's own test
  # (tests/core/testing) shows that check failing on a plant with hidden state.
  if grep -qE "${tsan_suites}" <<<"PlantConformance/0.ConcurrentEpisodesMatchSequentialOnes"; then
    tsan_targets+=(shipped_plants_conformance fmu_plant_conformance plant_conformance_kit_test)
  fi
  if ((${#tsan_targets[@]} == 0)); then
    echo "test.sh: no test matches '${tsan_suites}'" >&2
    exit 2
  fi
  cmake --build "${build_dir}" --parallel "${jobs}" --target "${tsan_targets[@]}"
  ctest --test-dir "${build_dir}" --output-on-failure --no-tests=error -j"${jobs}" \
    -R "${tsan_tests}"
else
  cmake --build "${build_dir}" --parallel "${jobs}"
  ctest --test-dir "${build_dir}" --output-on-failure --no-tests=error -j"${jobs}"
fi
