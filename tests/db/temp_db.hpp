// A results-file path under the test temp directory, unique per test, process and `tag` (for
// tests that need several files), removed (with its -wal and -shm companions) when it goes.
#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace pipeflow::db::testing {

class TempDb {
 public:
  explicit TempDb(const std::string& tag = "") {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = (std::filesystem::path(::testing::TempDir()) /
             ("pipeflow_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
              std::to_string(::getpid()) + (tag.empty() ? "" : "_" + tag) + ".db"))
                .string();
    remove();
  }
  ~TempDb() { remove(); }
  TempDb(const TempDb&) = delete;
  TempDb& operator=(const TempDb&) = delete;

  const std::string& path() const { return path_; }

 private:
  void remove() const {
    std::error_code ignored;
    for (const char* suffix : {"", "-wal", "-shm", "-journal"})
      std::filesystem::remove(path_ + suffix, ignored);
  }
  std::string path_;
};

}  // namespace pipeflow::db::testing
