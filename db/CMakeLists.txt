# pipeflow_db: the results file (SQLite). Thin RAII over the C API (sqlite.*), the versioned
# schema (schema.*), byte encodings and checksums (codec.*), and the Store (store.*).
add_library(pipeflow_db sqlite.cpp schema.cpp codec.cpp store.cpp)
target_include_directories(pipeflow_db PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pipeflow_db PUBLIC SQLite::SQLite3
  PRIVATE nlohmann_json::nlohmann_json pipeflow_warnings)
