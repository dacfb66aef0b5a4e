# libFuzzer target spec_fuzzer (PIPEFLOW_FUZZ=ON, clang only; scripts/fuzz.sh builds and runs it).
# It compiles the parser and validator sources itself, instrumented with
# -fsanitize=fuzzer,address,undefined, so that coverage guidance and the sanitizers reach them; the
# project's libraries and the normal build are untouched.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "PIPEFLOW_FUZZ needs clang++ (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

set(PIPEFLOW_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
add_executable(spec_fuzzer spec_fuzzer.cpp
  ${PROJECT_SOURCE_DIR}/engine/scene_error.cpp
  ${PROJECT_SOURCE_DIR}/engine/json_reader.cpp
  ${PROJECT_SOURCE_DIR}/engine/scene.cpp
  ${PROJECT_SOURCE_DIR}/sweep/spec.cpp
  ${PROJECT_SOURCE_DIR}/sweep/refine_spec.cpp)
target_include_directories(spec_fuzzer PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(spec_fuzzer PRIVATE ${PIPEFLOW_FUZZ_FLAGS} -g)
target_link_options(spec_fuzzer PRIVATE ${PIPEFLOW_FUZZ_FLAGS})
# The refine block's checks name the results a run stores (sweep/scene_run, analysis/run_analysis):
# those come uninstrumented from the project's library.
target_link_libraries(spec_fuzzer PRIVATE pipeflow_sweep nlohmann_json::nlohmann_json Eigen3::Eigen OpenSSL::Crypto)
set_target_properties(spec_fuzzer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
