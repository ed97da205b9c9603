# Included from the top-level CMakeLists.txt when GAINSCHED_FUZZ is ON, before any target is
# declared: the library, the plugins and the fuzz targets all build with AddressSanitizer and
# UndefinedBehaviorSanitizer, and with libFuzzer's coverage instrumentation, so that a bug in a
# plugin is found (and reported) like a bug in the core.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR
    "GAINSCHED_FUZZ needs clang's libFuzzer: configure with -DCMAKE_CXX_COMPILER=clang++ "
    "(Debian: apt-get install clang libclang-rt-14-dev, or scripts/install-deps.sh --fuzz)")
endif()
# -fsanitize=fuzzer-no-link instruments without linking libFuzzer's main(); only the fuzz
# targets link it (fuzz/CMakeLists.txt). A UBSan finding aborts, so libFuzzer keeps it as a crash.
# Debug information comes from the build type (scripts/sanitizer-build.sh: -O1 -g1, line tables,
# enough for file:line stacks and three times cheaper to compile than -g).
add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                    -fno-omit-frame-pointer)
add_link_options(-fsanitize=address,undefined)
# What an executable built elsewhere against this build needs (the runtime must come first):
# tests/install gives them to the out-of-tree conformance consumer.
set(GAINSCHED_SANITIZER_CXX_FLAGS
    "-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer")
set(GAINSCHED_SANITIZER_LINK_FLAGS "-fsanitize=address,undefined")
