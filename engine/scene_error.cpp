#include "engine/scene_error.hpp"

namespace pipeflow {

std::string InputIssue::text() const {
  std::string s = path.empty() ? std::string("(document)") : path;
  if (!value.empty()) s += " = " + value;
  return s + ": " + message;
}

static std::string join(const std::vector<InputIssue>& issues) {
  std::string s;
  for (const auto& i : issues) {
    if (!s.empty()) s += "\n";
    s += i.text();
  }
  return s;
}

InputError::InputError(std::vector<InputIssue> issues)
    : std::runtime_error(join(issues)), issues_(std::move(issues)) {}

}  // namespace pipeflow
