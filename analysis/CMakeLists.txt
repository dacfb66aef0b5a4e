# pipeflow_analysis: statistics and (later) pictures over plain arrays; no simulation inside.
add_library(pipeflow_analysis batch_means.cpp)
target_include_directories(pipeflow_analysis PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pipeflow_analysis PRIVATE pipeflow_warnings)
