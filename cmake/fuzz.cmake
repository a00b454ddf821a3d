# TTBOT_FUZZ=ON: the libFuzzer build (tests/fuzz). Every library of the project is compiled with
# AddressSanitizer, UndefinedBehaviorSanitizer and libFuzzer's coverage instrumentation
# (fuzzer-no-link), so a fuzz target sees memory errors and undefined behaviour anywhere in the
# code its input reaches, and the fuzzer is guided by coverage of all of it; only the targets
# themselves link libFuzzer's main (-fsanitize=fuzzer, tests/fuzz/CMakeLists.txt).
# UBSan does not recover: any report aborts the run, so it counts as a crash.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "TTBOT_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
endif()
set(TTBOT_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all)
add_compile_options(${TTBOT_SANITIZERS} -fsanitize=fuzzer-no-link -fno-omit-frame-pointer -g)
add_link_options(${TTBOT_SANITIZERS})
# Asserts stay on whatever the build type (-UNDEBUG after its -DNDEBUG): a debug-only assert that
# an input reaches is a finding too (Eigen's index checks among them).
add_compile_options(-UNDEBUG)
