# pipeflow_engine: one run of the physics. Depends on Eigen and nlohmann-json only.
add_library(pipeflow_engine
  scene_error.cpp json_reader.cpp scene.cpp material.cpp particles.cpp texture.cpp
  init.cpp neighbors.cpp engine.cpp observers.cpp impact.cpp reference_step.cpp simd.cpp
  kernels/kick_drift.cpp)
target_include_directories(pipeflow_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pipeflow_engine PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE pipeflow_warnings)
