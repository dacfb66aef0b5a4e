# Time-step benchmarks (the time step against the error, docs/performance.md); not tests, not run by ctest.
add_executable(restitution_dt restitution_dt.cpp)
target_link_libraries(restitution_dt PRIVATE pipeflow_engine)
