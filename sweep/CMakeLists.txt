# pipeflow_sweep: running scenes (and later campaigns) and the CLI subcommands; the binary.
add_library(pipeflow_sweep scene_run.cpp run_files.cpp spec.cpp scheduler.cpp cmd_simulate.cpp cmd_campaign.cpp cmd_cluster.cpp cmd_impact.cpp
  run_analysis.cpp plot_data.cpp cmd_analyze.cpp cmd_plot.cpp wire.cpp)
target_include_directories(pipeflow_sweep PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pipeflow_sweep PUBLIC pipeflow_engine pipeflow_analysis pipeflow_plot CLI11::CLI11 OpenSSL::Crypto pipeflow_db TBB::tbb
  PRIVATE pipeflow_warnings)
# MPI mode (run/resume --mpi): the real one when MPI was found, else a stub that refuses --mpi.
if(PIPEFLOW_HAVE_MPI)
  target_sources(pipeflow_sweep PRIVATE mpi_campaign.cpp)
  target_link_libraries(pipeflow_sweep PRIVATE MPI::MPI_CXX)
  target_compile_definitions(pipeflow_sweep PRIVATE PIPEFLOW_HAVE_MPI)
else()
  target_sources(pipeflow_sweep PRIVATE mpi_unavailable.cpp)
endif()

add_executable(pipeflow main.cpp)
target_link_libraries(pipeflow PRIVATE pipeflow_sweep pipeflow_warnings)
# The binary lives at build/pipeflow, as the README says.
set_target_properties(pipeflow PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
