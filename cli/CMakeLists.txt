# The `pipeflow` binary: one file per command family (parse arguments, call a library function,
# print), the helpers only commands use (plot_data: a campaign's table for figures; run_files:
# what `simulate --out` writes) and cli/common (opening a results file, resolving a campaign,
# loading a finished run). Links CLI11 and the figures (cairo); no physics, SQL or scheduling here.
add_executable(pipeflow main.cpp common.cpp cmd_simulate.cpp cmd_impact.cpp cmd_campaign.cpp
  cmd_cluster.cpp cmd_analyze.cpp cmd_plot.cpp plot_data.cpp plot_figures.cpp cmd_report.cpp cmd_plot_search.cpp run_files.cpp
  usage_error.cpp)
target_include_directories(pipeflow PRIVATE ${PROJECT_SOURCE_DIR})
# `pipeflow slurm` names the installed binary of this version when there is one (cmd_cluster.cpp).
include(GNUInstallDirs)
target_compile_definitions(pipeflow PRIVATE PIPEFLOW_INSTALLED_BINARY="${CMAKE_INSTALL_FULL_BINDIR}/pipeflow")
target_link_libraries(pipeflow PRIVATE pipeflow_sweep pipeflow_plot CLI11::CLI11 pipeflow_version
  OpenSSL::Crypto pipeflow_warnings)
# The binary lives at build/pipeflow, as the README says.
# Unity batches of 7 (2 compiler runs for 14 files, one per core): CLI11 2.1 is header-only and
# each file that includes it compiles its validator objects and their code again, which without
# batches is most of the binary's compile time (measured: docs/history/ci-log.md).
set_target_properties(pipeflow PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}
  UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 7)
