cmake_minimum_required(VERSION 3.22)
project(ergbd VERSION 0.1.0 DESCRIPTION "Event-based RGB-D sensing with structured light" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ERGBD_BUILD_TESTS "Build the unit tests" ON)
option(ERGBD_BUILD_BENCH "Build the benchmarks" ON)
option(ERGBD_BUILD_FUZZ "Build the libFuzzer targets with clang (when clang is found)" ON)

# The real recordings the tests read, beside the checkout.
set(ERGBD_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH "The shared folder with data/real")

find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

set(ERGBD_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

configure_file(cmake/version.hpp.in ${CMAKE_BINARY_DIR}/generated/ergbd/version.hpp @ONLY)

if(ERGBD_BUILD_TESTS)
  enable_testing()
endif()
add_subdirectory(src)
add_subdirectory(apps)
add_subdirectory(examples)
if(ERGBD_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(ERGBD_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(ERGBD_BUILD_FUZZ)
  include(cmake/fuzz.cmake)
endif()
