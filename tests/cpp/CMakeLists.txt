# One gtest executable per tests/cpp/<folder>/<name>_test.cc, mirroring cpp/<folder>/.
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB_RECURSE TTBOT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(_src ${TTBOT_TEST_SOURCES})
  get_filename_component(_name ${_src} NAME_WE)
  # A C companion <name>_support.c (e.g. interposers) joins its test's executable.
  get_filename_component(_dir ${_src} DIRECTORY)
  set(_support)
  if(EXISTS ${_dir}/${_name}_support.c)
    set(_support ${_dir}/${_name}_support.c)
  endif()
  add_executable(${_name} ${_src} ${_support})
  target_link_libraries(${_name} PRIVATE ttbot_core GTest::gtest_main ${CMAKE_DL_LIBS})
  target_compile_definitions(${_name} PRIVATE TTBOT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(${_name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # support/
  gtest_discover_tests(${_name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endforeach()
# The shipped files where a binary of this folder looks for them
# (common/shipped_file.h: <its folder>/config/).
configure_file(${PROJECT_SOURCE_DIR}/config/racket_tracker.yaml ${CMAKE_CURRENT_BINARY_DIR}/config/racket_tracker.yaml COPYONLY)
