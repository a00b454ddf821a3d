# Generates the LCM message types of msgs/*.lcm for C++ (headers), Python (installed inside the
# ttbot package as ttbot.msgs) and Java (ttbot_msgs.jar, when a JDK is present; lcm-spy uses it).

file(GLOB TTBOT_LCM_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/msgs/*.lcm)
set(TTBOT_MSGS_CPP_DIR ${CMAKE_BINARY_DIR}/generated/cpp)
set(TTBOT_MSGS_PY_DIR ${CMAKE_BINARY_DIR}/generated/py)
set(TTBOT_MSGS_JAVA_DIR ${CMAKE_BINARY_DIR}/generated/java)

set(_cpp_headers)
set(_py_modules)
foreach(_lcm ${TTBOT_LCM_FILES})
  get_filename_component(_name ${_lcm} NAME_WE)
  list(APPEND _cpp_headers ${TTBOT_MSGS_CPP_DIR}/ttbot_msgs/${_name}.hpp)
  list(APPEND _py_modules ${TTBOT_MSGS_PY_DIR}/ttbot_msgs/${_name}.py)
endforeach()

add_custom_command(
  OUTPUT ${_cpp_headers} ${_py_modules} ${TTBOT_MSGS_PY_DIR}/ttbot_msgs/__init__.py
  COMMAND ${CMAKE_COMMAND} -E remove_directory ${TTBOT_MSGS_PY_DIR}/ttbot_msgs
  COMMAND ${LCM_GEN} -x --cpp-hpath ${TTBOT_MSGS_CPP_DIR} ${TTBOT_LCM_FILES}
  COMMAND ${LCM_GEN} -p --ppath ${TTBOT_MSGS_PY_DIR} ${TTBOT_LCM_FILES}
  DEPENDS ${TTBOT_LCM_FILES}
  COMMENT "lcm-gen: C++ and Python message types"
  VERBATIM)
add_custom_target(ttbot_msgs_gen ALL DEPENDS ${_cpp_headers} ${_py_modules})

add_library(ttbot_msgs INTERFACE)
add_dependencies(ttbot_msgs ttbot_msgs_gen)
target_include_directories(ttbot_msgs INTERFACE ${TTBOT_MSGS_CPP_DIR})

find_package(Java COMPONENTS Development QUIET)
find_file(LCM_JAR lcm.jar PATHS /usr/share/java /usr/local/share/java)
set(TTBOT_MSGS_JAR "")
if(Java_JAVAC_EXECUTABLE AND Java_JAR_EXECUTABLE AND LCM_JAR)
  set(TTBOT_MSGS_JAR ${CMAKE_BINARY_DIR}/generated/ttbot_msgs.jar)
  add_custom_command(
    OUTPUT ${TTBOT_MSGS_JAR}
    COMMAND ${CMAKE_COMMAND} -E remove_directory ${TTBOT_MSGS_JAVA_DIR}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${TTBOT_MSGS_JAVA_DIR}/classes
    COMMAND ${LCM_GEN} -j --jpath ${TTBOT_MSGS_JAVA_DIR}/src ${TTBOT_LCM_FILES}
    COMMAND sh -c "${Java_JAVAC_EXECUTABLE} -nowarn -source 8 -target 8 -cp ${LCM_JAR} -d ${TTBOT_MSGS_JAVA_DIR}/classes ${TTBOT_MSGS_JAVA_DIR}/src/ttbot_msgs/*.java 2>/dev/null || ${Java_JAVAC_EXECUTABLE} -nowarn -cp ${LCM_JAR} -d ${TTBOT_MSGS_JAVA_DIR}/classes ${TTBOT_MSGS_JAVA_DIR}/src/ttbot_msgs/*.java"
    COMMAND ${Java_JAR_EXECUTABLE} cf ${TTBOT_MSGS_JAR} -C ${TTBOT_MSGS_JAVA_DIR}/classes .
    DEPENDS ${TTBOT_LCM_FILES}
    COMMENT "lcm-gen: Java message types (ttbot_msgs.jar for lcm-spy)"
    VERBATIM)
  add_custom_target(ttbot_msgs_java ALL DEPENDS ${TTBOT_MSGS_JAR})
else()
  message(STATUS "No JDK or lcm.jar: ttbot_msgs.jar (for lcm-spy) is not built")
endif()
