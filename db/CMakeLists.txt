# pipeflow_db: the results file (SQLite). Thin RAII over the C API (sqlite.*), the versioned
# schema (schema.*), byte encodings and checksums (codec.*), and the two handles on a file:
# db::Reader (reader.hpp, read-only by type) and db::Store (store.hpp, a Reader that also
# writes). Their code, one part per file: opening (open.cpp), campaigns (campaigns.cpp), the run
# ledger (run_ledger.cpp), the read side (reader.cpp), merging shard files (merge.cpp).
add_library(pipeflow_db sqlite.cpp schema.cpp codec.cpp open.cpp campaigns.cpp run_ledger.cpp
  reader.cpp merge.cpp)
target_include_directories(pipeflow_db PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(pipeflow_db PUBLIC SQLite::SQLite3
  PRIVATE nlohmann_json::nlohmann_json pipeflow_warnings)
