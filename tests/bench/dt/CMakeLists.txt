# Time-step benchmarks (issue 5 item 2); not tests, not run by ctest.
add_executable(restitution_dt restitution_dt.cpp)
target_link_libraries(restitution_dt PRIVATE pipeflow_engine)
