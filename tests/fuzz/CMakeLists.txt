# libFuzzer targets (TTBOT_FUZZ=ON, clang; cmake/fuzz.cmake instruments everything): one per
# input from outside that ttbot-rt parses — every LCM message the robot decodes, the model
# payloads, the config file and a camera calibration. <target>_fuzz.cc is fuzz_<target>.
#
# The seed corpora are made at build time by fuzz_make_seeds from the project's own encoders
# (corpus/<target>/ of this build folder). ctest -L fuzz runs each target briefly from its
# seeds; `ttbot fuzz` runs them for a nightly count (python/ttbot/fuzz.py).
set(TTBOT_FUZZ_TARGETS control_command model_listener gp_model policy_model racket_tracker_model striking_model
    system_config calibration)
set(TTBOT_FUZZ_CORPUS ${CMAKE_CURRENT_BINARY_DIR}/corpus)
# Executions of each target in ctest: seconds each, a smoke test of the targets and the seeds,
# from a fixed seed so that make test repeats itself (ttbot fuzz draws a new one every night).
set(TTBOT_FUZZ_TEST_RUNS 20000 CACHE STRING "executions per fuzz target in ctest")
# ... or this many seconds, whichever comes first: an input that reaches a slow path (a large
# tracker palette runs at ~30 executions a second under the sanitizers) must not stall make test.
set(TTBOT_FUZZ_TEST_SECONDS 60 CACHE STRING "seconds per fuzz target in ctest, at most")

add_executable(fuzz_make_seeds make_seeds.cc)
target_link_libraries(fuzz_make_seeds PRIVATE ttbot_core)
target_include_directories(fuzz_make_seeds PRIVATE ${PROJECT_SOURCE_DIR}/tests/cpp)  # support/
add_custom_command(OUTPUT ${TTBOT_FUZZ_CORPUS}/.stamp
  COMMAND ${CMAKE_COMMAND} -E remove_directory ${TTBOT_FUZZ_CORPUS}
  COMMAND fuzz_make_seeds ${TTBOT_FUZZ_CORPUS} ${PROJECT_SOURCE_DIR}
  COMMAND ${CMAKE_COMMAND} -E touch ${TTBOT_FUZZ_CORPUS}/.stamp
  DEPENDS fuzz_make_seeds
  COMMENT "Fuzz seed corpora" VERBATIM)

set(_all ${TTBOT_FUZZ_CORPUS}/.stamp)
foreach(t ${TTBOT_FUZZ_TARGETS})
  add_executable(fuzz_${t} ${t}_fuzz.cc)
  target_link_libraries(fuzz_${t} PRIVATE ttbot_core)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  list(APPEND _all fuzz_${t})
  # New inputs go to a scratch corpus ahead of the seeds (libFuzzer writes to its first
  # directory), crash artifacts beside it.
  set(_work ${CMAKE_CURRENT_BINARY_DIR}/work/${t})
  # A target's own flags (the config's dictionary and length bound), if the seed maker wrote any.
  add_test(NAME fuzz_${t}
    COMMAND sh -c "rm -rf \"$0\" && mkdir -p \"$0\" && b=$1 && f=$2 && shift 2 && exec \"$b\" -runs=${TTBOT_FUZZ_TEST_RUNS} -max_total_time=${TTBOT_FUZZ_TEST_SECONDS} -seed=1 -timeout=25 -print_final_stats=1 -artifact_prefix=\"$0/\" $(cat \"$f\" 2>/dev/null) \"$@\""
            ${_work} $<TARGET_FILE:fuzz_${t}> ${TTBOT_FUZZ_CORPUS}/${t}.flags ${_work} ${TTBOT_FUZZ_CORPUS}/${t})
  set_tests_properties(fuzz_${t} PROPERTIES LABELS fuzz TIMEOUT 600)
endforeach()
add_custom_target(ttbot_fuzz ALL DEPENDS ${_all})

# Where a binary of this folder looks for the shipped files (common/shipped_file.h).
configure_file(${PROJECT_SOURCE_DIR}/config/racket_tracker.yaml ${CMAKE_CURRENT_BINARY_DIR}/config/racket_tracker.yaml COPYONLY)
