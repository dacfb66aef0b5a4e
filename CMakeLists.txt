cmake_minimum_required(VERSION 3.22)
project(pipeflow VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the engine is useless at -O0.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(PIPEFLOW_NATIVE "Tune for the build machine (-march=native)" OFF)
option(PIPEFLOW_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PIPEFLOW_BUILD_BENCH "Build the Google Benchmark programs" ON)

add_library(pipeflow_warnings INTERFACE)
target_compile_options(pipeflow_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion)
if(PIPEFLOW_NATIVE)
  add_compile_options(-march=native)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenSSL REQUIRED)  # SHA-256 of canonical run parameters
find_package(SQLite3 REQUIRED)

add_subdirectory(engine)
add_subdirectory(analysis)
add_subdirectory(db)
add_subdirectory(sweep)

if(PIPEFLOW_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
