# pipeflow_sweep: the workflow — campaign specs and grids, canonical run ids, the scene runner, the
# run driver, the run ledger, the TBB scheduler with its single writer, and the MPI mode with its wire format.
# Links the engine, the store and the analysis library; neither CLI11 nor cairo (those are cli/'s).
add_library(pipeflow_sweep scene_run.cpp spec.cpp campaign_runs.cpp cost_probe.cpp text_file.cpp run_results.cpp run_export.cpp derived_results.cpp run_driver.cpp
  run_ledger.cpp process_deaths.cpp scheduler.cpp wire.cpp refine.cpp refine_spec.cpp refine_runs.cpp campaign_rounds.cpp replicates.cpp replicate_spec.cpp
  replicate_runs.cpp replicate_table.cpp vtk_xml.cpp snapshot_series.cpp run_table.cpp
  results_file.cpp)
target_include_directories(pipeflow_sweep PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pipeflow_sweep PUBLIC pipeflow_engine pipeflow_analysis pipeflow_db TBB::tbb
  PRIVATE OpenSSL::Crypto pipeflow_version pipeflow_warnings)
# MPI mode (run/resume --mpi): the real one when MPI was found, else a stub that refuses --mpi.
if(PIPEFLOW_HAVE_MPI)
  target_sources(pipeflow_sweep PRIVATE mpi_campaign.cpp)
  target_link_libraries(pipeflow_sweep PRIVATE MPI::MPI_CXX)
  target_compile_definitions(pipeflow_sweep PRIVATE PIPEFLOW_HAVE_MPI)
else()
  target_sources(pipeflow_sweep PRIVATE mpi_unavailable.cpp)
endif()
