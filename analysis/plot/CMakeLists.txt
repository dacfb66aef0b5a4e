# pipeflow_plot: figures (PNG, SVG, PDF) with cairo, from plain data (analysis types, no database).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
add_library(pipeflow_plot figure.cpp phase.cpp voronoi.cpp spacetime.cpp lines.cpp)
target_include_directories(pipeflow_plot PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pipeflow_plot PUBLIC pipeflow_analysis PkgConfig::CAIRO PRIVATE pipeflow_warnings)
