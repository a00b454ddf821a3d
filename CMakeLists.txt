cmake_minimum_required(VERSION 3.20)
project(ttbot VERSION 0.1.0 LANGUAGES C CXX)

# ttbot: one static, position-independent core library (`ttbot_core`) linked by the realtime
# binary `ttbot-rt` and by the Python extension `ttbot._core`.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(TTBOT_BUILD_TESTS "Build the C++ tests (ctest)" OFF)
option(TTBOT_BUILD_PYTHON "Build the Python extension ttbot._core" ON)
option(TTBOT_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; everything under ASan and UBSan)" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(mujoco REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)  # calibrations (FileStorage), rendering, detection
find_package(Threads REQUIRED)
find_package(nlohmann_json 3 REQUIRED)  # the summary JSON
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)  # HMAC-SHA256 of commands and models (wire/message_auth.h)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
find_program(LCM_GEN lcm-gen REQUIRED)

include(cmake/messages.cmake)

if(TTBOT_FUZZ)
  include(cmake/fuzz.cmake)  # sanitizer flags for every target below: before add_subdirectory(cpp)
endif()

add_subdirectory(cpp)

if(TTBOT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()

if(TTBOT_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
