// Reading JSON objects with defaults, type checks and unknown-key detection. Every problem is
// collected as an InputIssue naming its full path, so a user sees all mistakes at once.
#pragma once
#include <nlohmann/json.hpp>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "engine/scene_error.hpp"

namespace pipeflow {

using Json = nlohmann::json;

/// Parses JSON text; on a syntax error throws InputError naming line and column.
Json parse_json_text(const std::string& text, const std::string& source);
/// Reads and parses a JSON file (missing file: InputError).
Json parse_json_file(const std::string& path);

/// Sets the value at a dotted path ("pipe.texture.pitch") inside a document, creating objects on
/// the way (a non-object on the way is replaced). Components must be non-empty.
void set_json_path(Json& doc, const std::string& path, const Json& value);

/// Short printable form of a JSON value for error messages.
std::string json_brief(const Json& j);

/// Wraps one JSON object; each getter records the key as known and reports problems into the
/// shared issue list. finish() reports every key that no getter asked for.
class ObjectReader {
 public:
  ObjectReader(const Json* j, std::string path, std::vector<InputIssue>& issues);

  bool has(const std::string& key) const;
  double number(const std::string& key, double fallback);
  std::int64_t integer(const std::string& key, std::int64_t fallback);
  std::string string(const std::string& key, const std::string& fallback);
  std::optional<double> optional_number(const std::string& key);
  /// The raw sub-value (marks the key as known); nullptr when absent.
  const Json* raw(const std::string& key);
  std::string child_path(const std::string& key) const;
  void finish();
  void issue(const std::string& key, const std::string& message);
  void issue_value(const std::string& key, const Json& value, const std::string& message);
  const std::string& path() const { return path_; }
  std::vector<InputIssue>& issues() { return issues_; }

 private:
  const Json* j_;
  std::string path_;
  std::vector<InputIssue>& issues_;
  std::set<std::string> known_;
};

}  // namespace pipeflow
