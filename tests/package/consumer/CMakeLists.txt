# A project outside pipeflow that uses the installed package (tests/package/install_test.sh).
cmake_minimum_required(VERSION 3.22)
project(pipeflow_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(pipeflow 0.2 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE pipeflow::engine pipeflow::db)
