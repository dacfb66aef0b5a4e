// The exception types of db/: every database problem is a StoreError, with a message that names
// the file and the operation (or SQL) that failed. Two subtypes mark the caller's own mistakes,
// so that a command line can tell bad input (exit 2) from a broken or busy file.
#pragma once
#include <stdexcept>

namespace pipeflow::db {

/// Thrown for every database problem; the message names the file and what failed.
class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Statement: the SQL text holds no statement, or more than one (only one is ever prepared).
class NotOneStatement : public StoreError {
 public:
  using StoreError::StoreError;
};

/// Reader::query: the statement itself is refused (it could write, changes the connection, or is
/// not a single statement). Never thrown for I/O, locking or corruption: those stay StoreError.
class QueryRefused : public StoreError {
 public:
  using StoreError::StoreError;
};

}  // namespace pipeflow::db
