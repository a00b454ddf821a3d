# Every folder of cpp/ is a sub-namespace of ttbot (ttbot::world, ttbot::rt, ...). All sources
# except the binary's main and the Python bindings go into one static library.
file(GLOB TTBOT_CORE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/common/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/wire/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/world/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/kinematics/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/control/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/perception/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/prediction/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/planning/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/decision/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/opponent/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/imaging/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/rt/*.cc)

add_library(ttbot_core STATIC ${TTBOT_CORE_SOURCES})
target_include_directories(ttbot_core PUBLIC ${PROJECT_SOURCE_DIR}/cpp)
target_link_libraries(ttbot_core PUBLIC
  Eigen3::Eigen mujoco::mujoco yaml-cpp PkgConfig::LCM Threads::Threads ttbot_msgs opencv_core opencv_imgproc
  ${CMAKE_DL_LIBS})
target_compile_options(ttbot_core PRIVATE -Wall -Wextra -Wno-unused-parameter)
target_compile_definitions(ttbot_core PUBLIC TTBOT_VERSION="${PROJECT_VERSION}")

# [models pushed over LCM] The shipped data files, where the running code looks for them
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
target_link_libraries(ttbot-rt PRIVATE ttbot_core)
# The default configuration shipped in the package is the C++ defaults, printed with their
# descriptions: the field list in the structs stays the only list.
set(TTBOT_DEFAULT_CONFIG ${CMAKE_BINARY_DIR}/py/ttbot/config/default.yaml)
add_custom_command(TARGET ttbot-rt POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/py/ttbot/config
  COMMAND sh -c "$<TARGET_FILE:ttbot-rt> --print-config > ${TTBOT_DEFAULT_CONFIG}"
  VERBATIM)
install(FILES ${TTBOT_DEFAULT_CONFIG} ${TTBOT_SHIPPED_FILES} DESTINATION ttbot/config)  # [models pushed over LCM] + shipped files
if(DEFINED SKBUILD_SCRIPTS_DIR)
  install(TARGETS ttbot-rt RUNTIME DESTINATION ${SKBUILD_SCRIPTS_DIR})
else()
  install(TARGETS ttbot-rt RUNTIME DESTINATION bin)
endif()

# Latency and throughput of every stage of the realtime core (`ttbot bench` runs it).
add_executable(ttbot-bench app/ttbot_bench_main.cc app/bench_planning.cc app/bench_perception.cc
  app/bench_racket.cc app/bench_racket3d.cc)
target_link_libraries(ttbot-bench PRIVATE ttbot_core)
if(DEFINED SKBUILD_SCRIPTS_DIR)
  install(TARGETS ttbot-bench RUNTIME DESTINATION ${SKBUILD_SCRIPTS_DIR})
else()
  install(TARGETS ttbot-bench RUNTIME DESTINATION bin)
endif()

if(TTBOT_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  file(GLOB TTBOT_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bindings/*.cc)
  # No LTO: the extension must compute what ttbot-rt computes, bit for bit (tests compare logs).
  pybind11_add_module(_core NO_EXTRAS ${TTBOT_BINDING_SOURCES})
  target_link_libraries(_core PRIVATE ttbot_core)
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
