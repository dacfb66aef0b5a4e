# pipeflow_analysis: statistics over plain arrays (flux, waves, axial and radial segregation and its
# growth, collision rates, regimes, fundamental diagram, whether a flux has settled); no simulation,
# no database inside.
# pipeflow_plot (analysis/plot/): cairo figures.
add_library(pipeflow_analysis batch_means.cpp space_time.cpp flux.cpp wave_speed.cpp segregation.cpp
  regime.cpp texture_frequency.cpp fundamental.cpp run_analysis.cpp radial_segregation.cpp growth.cpp
  index_history.cpp layering.cpp core_share.cpp convergence.cpp)
target_include_directories(pipeflow_analysis PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pipeflow_analysis PRIVATE pipeflow_warnings)

add_subdirectory(plot)
