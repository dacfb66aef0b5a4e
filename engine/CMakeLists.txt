# pipeflow_engine: one run of the physics. Depends on Eigen, nlohmann-json and TBB (threads inside a run).
add_library(pipeflow_engine
  scene_error.cpp json_reader.cpp scene.cpp material.cpp particles.cpp texture.cpp
  init.cpp neighbors.cpp engine.cpp observers.cpp impact.cpp reference_step.cpp simd.cpp
  kernels/kick_drift.cpp
  # The 16 Simulation variants, four per file so that they compile in parallel.
  variants/brilliantov_plain.cpp variants/brilliantov_textured.cpp
  variants/liggghts_hertz_plain.cpp variants/liggghts_hertz_textured.cpp)
target_include_directories(pipeflow_engine PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(pipeflow_engine PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json TBB::tbb
  PRIVATE pipeflow_warnings)
# Sanitizer builds compile the step loop once instead of once per instruction set (the kick/drift
# kernels keep every width): engine/isa_dispatch.hpp, with_step_isa().
if(PIPEFLOW_SANITIZE)
  target_compile_definitions(pipeflow_engine PUBLIC PIPEFLOW_ONE_STEP_LOOP)
endif()
