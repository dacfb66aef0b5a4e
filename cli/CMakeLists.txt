# The `pipeflow` binary: one file per command family (parse arguments, call a library function,
# print), the helpers only commands use (plot_data: a campaign's table for figures; run_files:
# what `simulate --out` writes) and cli/common (opening a results file, resolving a campaign,
# loading a finished run). Links CLI11 and the figures (cairo); no physics, SQL or scheduling here.
add_executable(pipeflow main.cpp common.cpp cmd_simulate.cpp cmd_impact.cpp cmd_campaign.cpp
  cmd_cluster.cpp cmd_analyze.cpp cmd_plot.cpp plot_data.cpp plot_figures.cpp cmd_report.cpp cmd_plot_search.cpp run_files.cpp)
target_include_directories(pipeflow PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(pipeflow PRIVATE pipeflow_sweep pipeflow_plot CLI11::CLI11 pipeflow_version
  OpenSSL::Crypto pipeflow_warnings)
# The binary lives at build/pipeflow, as the README says.
set_target_properties(pipeflow PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
