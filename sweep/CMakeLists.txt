# pipeflow_sweep: running scenes (and later campaigns) and the CLI subcommands; the binary.
add_library(pipeflow_sweep scene_run.cpp run_files.cpp spec.cpp scheduler.cpp cmd_simulate.cpp cmd_campaign.cpp cmd_cluster.cpp cmd_impact.cpp
  run_analysis.cpp plot_data.cpp cmd_analyze.cpp cmd_plot.cpp)
target_include_directories(pipeflow_sweep PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pipeflow_sweep PUBLIC pipeflow_engine pipeflow_analysis pipeflow_plot CLI11::CLI11 OpenSSL::Crypto pipeflow_db TBB::tbb
  PRIVATE pipeflow_warnings)

add_executable(pipeflow main.cpp)
target_link_libraries(pipeflow PRIVATE pipeflow_sweep pipeflow_warnings)
# The binary lives at build/pipeflow, as the README says.
set_target_properties(pipeflow PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
