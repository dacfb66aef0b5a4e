// The one exception type of db/: every database problem, with a message that names the file and
// the operation (or SQL) that failed.
#pragma once
#include <stdexcept>

namespace pipeflow::db {

/// Thrown for every database problem; the message names the file and what failed.
class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace pipeflow::db
