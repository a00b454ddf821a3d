# Every folder of cpp/ is a sub-namespace of ttbot (ttbot::perception, ttbot::sim, ...) and one
# layer: a static, position-independent library ttbot_<layer> linked to exactly the layers that
# cmake/layers.cmake allows, whose includes every build checks against that table. ttbot_core is
# all of them, for the binaries, the Python extension and the tests.
include(${PROJECT_SOURCE_DIR}/cmake/layers.cmake)
set(TTBOT_LAYER_CHECK ${PROJECT_SOURCE_DIR}/cmake/check_layer_includes.cmake)

# The include check of one layer, re-run whenever one of its files or the table changes.
function(ttbot_layer_check layer)
  file(GLOB_RECURSE files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.h
       ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.c)
  set(stamp ${CMAKE_CURRENT_BINARY_DIR}/layer_checks/${layer}.ok)
  add_custom_command(OUTPUT ${stamp}
    COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR} -DLAYER=${layer} -DSTAMP=${stamp} -P ${TTBOT_LAYER_CHECK}
    DEPENDS ${files} ${PROJECT_SOURCE_DIR}/cmake/layers.cmake ${TTBOT_LAYER_CHECK}
    COMMENT "Checking the includes of layer ${layer}" VERBATIM)
  add_custom_target(ttbot_${layer}_includes DEPENDS ${stamp})
endfunction()

set(TTBOT_LAYER_EXTERNALS_common Eigen3::Eigen yaml-cpp Threads::Threads ${CMAKE_DL_LIBS})  # dladdr: common/shipped_file
set(TTBOT_LAYER_EXTERNALS_models Eigen3::Eigen mujoco::mujoco)
set(TTBOT_LAYER_EXTERNALS_perception opencv_core opencv_imgproc)
set(TTBOT_LAYER_EXTERNALS_wire PkgConfig::LCM Threads::Threads OpenSSL::Crypto)
set(TTBOT_LAYER_EXTERNALS_sim mujoco::mujoco opencv_core opencv_imgproc)
set(TTBOT_LAYER_EXTERNALS_rt Threads::Threads nlohmann_json::nlohmann_json)
set(TTBOT_LAYER_EXTERNALS_robot opencv_core)

# The striking confidences' exp (prediction/kernel_exp.h): without trapping math its selects and
# clamps if-convert, so the loop vectorises (FP exceptions are never enabled in ttbot).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/prediction/kernel_exp.cc PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
# The GP query's products (prediction/gp_query_kernels.h): their dot products vectorise only if
# the sums may be reassociated (lane-wise partial sums; ~1e-16 relative, well inside the 1e-9
# agreement with Python), and the squared distances' loops like the striking exp's.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/prediction/gp_query_kernels.cc PROPERTIES COMPILE_OPTIONS
  "-fno-trapping-math;-fassociative-math;-fno-signed-zeros")
# The same for the normals' Box–Muller transform (common/box_muller.h), whose sqrt never sees a
# negative argument (−2 ln u ≥ 0), so it need not set errno.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/common/box_muller.cc PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-fno-math-errno")

add_library(ttbot_core INTERFACE)
foreach(layer ${TTBOT_LAYERS})
  ttbot_layer_check(${layer})
  if(layer STREQUAL "app" OR layer STREQUAL "bindings")
    continue()  # executables and the extension, below
  endif()
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.cc)
  add_library(ttbot_${layer} STATIC ${sources})
  add_dependencies(ttbot_${layer} ttbot_${layer}_includes)
  target_include_directories(ttbot_${layer} PUBLIC ${PROJECT_SOURCE_DIR}/cpp)
  target_compile_options(ttbot_${layer} PRIVATE -Wall -Wextra -Wno-unused-parameter)
  target_compile_definitions(ttbot_${layer} PUBLIC TTBOT_VERSION="${PROJECT_VERSION}")
  target_link_libraries(ttbot_${layer} PUBLIC Eigen3::Eigen ${TTBOT_LAYER_EXTERNALS_${layer}})
  foreach(dep ${TTBOT_LAYER_DEPS_${layer}})
    if(dep STREQUAL "ttbot_msgs")
      target_link_libraries(ttbot_${layer} PUBLIC ttbot_msgs)  # the generated LCM types
    else()
      target_link_libraries(ttbot_${layer} PUBLIC ttbot_${dep})
    endif()
  endforeach()
  target_link_libraries(ttbot_core INTERFACE ttbot_${layer})
endforeach()

# The shipped data files, where the running code looks for them
# (common/shipped_file.h): <build>/share/ttbot beside <build>/cpp (ttbot-rt, ttbot-bench) and
# <build>/py/ttbot/config (ttbot._core) in the build tree; share/ttbot and ttbot/config installed.
set(TTBOT_SHIPPED_FILES ${PROJECT_SOURCE_DIR}/config/racket_tracker.yaml)
foreach(_f ${TTBOT_SHIPPED_FILES})
  get_filename_component(_n ${_f} NAME)
  configure_file(${_f} ${CMAKE_BINARY_DIR}/share/ttbot/${_n} COPYONLY)
  configure_file(${_f} ${CMAKE_BINARY_DIR}/py/ttbot/config/${_n} COPYONLY)
endforeach()
if(DEFINED SKBUILD_DATA_DIR)
  install(FILES ${TTBOT_SHIPPED_FILES} DESTINATION ${SKBUILD_DATA_DIR}/share/ttbot)
else()
  install(FILES ${TTBOT_SHIPPED_FILES} DESTINATION share/ttbot)
endif()

add_executable(ttbot-rt app/ttbot_rt_main.cc)
add_dependencies(ttbot-rt ttbot_app_includes)
target_link_libraries(ttbot-rt PRIVATE ttbot_core)
# The default configuration shipped in the package is the C++ defaults, printed with their
# descriptions: the field list in the structs stays the only list.
set(TTBOT_DEFAULT_CONFIG ${CMAKE_BINARY_DIR}/py/ttbot/config/default.yaml)
add_custom_command(TARGET ttbot-rt POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/py/ttbot/config
  COMMAND sh -c "$<TARGET_FILE:ttbot-rt> --print-config > ${TTBOT_DEFAULT_CONFIG}"
  VERBATIM)
install(FILES ${TTBOT_DEFAULT_CONFIG} ${TTBOT_SHIPPED_FILES} DESTINATION ttbot/config)
if(DEFINED SKBUILD_SCRIPTS_DIR)
  install(TARGETS ttbot-rt RUNTIME DESTINATION ${SKBUILD_SCRIPTS_DIR})
else()
  install(TARGETS ttbot-rt RUNTIME DESTINATION bin)
endif()

# Latency and throughput of every stage of the realtime core (`ttbot bench` runs it).
add_executable(ttbot-bench app/ttbot_bench_main.cc app/bench_planning.cc app/bench_perception.cc
  app/bench_racket.cc app/bench_racket3d.cc app/bench_gp.cc app/bench_auth.cc app/bench_policy.cc app/bench_striking.cc)
add_dependencies(ttbot-bench ttbot_app_includes)
target_link_libraries(ttbot-bench PRIVATE ttbot_core)
if(DEFINED SKBUILD_SCRIPTS_DIR)
  install(TARGETS ttbot-bench RUNTIME DESTINATION ${SKBUILD_SCRIPTS_DIR})
else()
  install(TARGETS ttbot-bench RUNTIME DESTINATION bin)
endif()

# The executive with one task that does nothing: the host's own timer behaviour beside ttbot-rt's
# control task, same machine, same time (`ttbot soak --realtime`). Built from the executive's own
# sources rather than the rt layer, so that nothing else (world, cameras, wire) is linked in.
add_executable(ttbot-bare-loop app/ttbot_bare_loop_main.cc rt/clock.cc rt/executive.cc rt/tick_lock.cc rt/period_stats.cc
  rt/scheduling.cc common/tick_scope.cc common/atomic_file.cc common/async_stage.cc)
add_dependencies(ttbot-bare-loop ttbot_app_includes)
target_include_directories(ttbot-bare-loop PRIVATE ${PROJECT_SOURCE_DIR}/cpp)
if(DEFINED SKBUILD_SCRIPTS_DIR)
  install(TARGETS ttbot-bare-loop RUNTIME DESTINATION ${SKBUILD_SCRIPTS_DIR})
else()
  install(TARGETS ttbot-bare-loop RUNTIME DESTINATION bin)
endif()

if(TTBOT_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  file(GLOB TTBOT_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bindings/*.cc)
  # No LTO: the extension must compute what ttbot-rt computes, bit for bit (tests compare logs).
  pybind11_add_module(_core NO_EXTRAS ${TTBOT_BINDING_SOURCES})
  target_link_libraries(_core PRIVATE ttbot_core)
  add_dependencies(_core ttbot_bindings_includes)
  # The development tree keeps the extension and the generated messages under build/py/ttbot,
  # which python/ttbot/__init__.py adds to the package path.
  set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/py/ttbot)
  add_custom_command(TARGET _core POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E copy_directory ${TTBOT_MSGS_PY_DIR}/ttbot_msgs ${CMAKE_BINARY_DIR}/py/ttbot/msgs)
  if(TTBOT_MSGS_JAR)
    add_dependencies(_core ttbot_msgs_java)
    add_custom_command(TARGET _core POST_BUILD
      COMMAND ${CMAKE_COMMAND} -E copy ${TTBOT_MSGS_JAR} ${CMAKE_BINARY_DIR}/py/ttbot/share/ttbot_msgs.jar)
  endif()
  install(TARGETS _core LIBRARY DESTINATION ttbot)
  install(DIRECTORY ${TTBOT_MSGS_PY_DIR}/ttbot_msgs/ DESTINATION ttbot/msgs)
  if(TTBOT_MSGS_JAR)
    install(FILES ${TTBOT_MSGS_JAR} DESTINATION ttbot/share)
  endif()
endif()
