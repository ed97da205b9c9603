# Sourced by scripts/test.sh --sanitize and scripts/fuzz.sh (not run on its own): the one
# AddressSanitizer + UndefinedBehaviorSanitizer build that serves both the test suite and the
# libFuzzer targets, so CI compiles the sanitized code once.
#
# clang, because libFuzzer is clang's, and because it compiles this code base under the
# sanitizers about three times faster than gcc (a design/local_model.cpp: gcc -O2 -g 130 s,
# clang -O1 -g1 36 s; docs/ci.md). -O1 is what the sanitizers' authors recommend; -g1 (line
# tables) is all a sanitizer report needs for file:line stacks.
#
# Defines sanitize_build_dir and the sanitize_cmake_args array; expects ${root}.
sanitize_build_dir=${SANITIZE_BUILD_DIR:-${root}/build-sanitize}
sanitize_cmake_args=(
  -G Ninja
  -DCMAKE_C_COMPILER=clang
  -DCMAKE_CXX_COMPILER=clang++
  -DCMAKE_BUILD_TYPE=RelWithDebInfo
  "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG"
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG"
  # fuzz/FuzzFlags.cmake: ASan + UBSan (no recovery) and libFuzzer's coverage on every target.
  -DGAINSCHED_FUZZ=ON
  -DBUILD_TESTING=ON
  -DGAINSCHED_WARNINGS_AS_ERRORS=ON
  # Benchmarks are timed in Release only; the Python module's tests cannot run under a sanitizer
  # without preloading its runtime into python3 (docs/python.md); MPI's runtime reports leaks of
  # its own.
  -DGAINSCHED_BUILD_BENCHMARKS=OFF
  -DGAINSCHED_PYTHON=OFF
  -DGAINSCHED_MPI=OFF
)
