// Errors in a scene or spec: each names the JSON path and the offending value.
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

namespace pipeflow {

/// One problem found in the input: where (a JSON path such as "pipe.texture.pitch"), the value
/// as written, and what is wrong with it.
struct InputIssue {
  std::string path;
  std::string value;
  std::string message;
  std::string text() const;  ///< "pipe.aspect_ratio = 0.5: must be at least 1 (D/d)"
};

/// Thrown when a scene or spec is invalid; carries every problem found, not only the first.
class InputError : public std::runtime_error {
 public:
  explicit InputError(std::vector<InputIssue> issues);
  const std::vector<InputIssue>& issues() const { return issues_; }

 private:
  std::vector<InputIssue> issues_;
};

}  // namespace pipeflow
