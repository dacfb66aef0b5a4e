#include "engine/json_reader.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

namespace pipeflow {

Json parse_json_text(const std::string& text, const std::string& source) {
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    // e.byte is 1-based offset of the failing character; turn it into line and column.
    std::size_t byte = e.byte == 0 ? 0 : e.byte - 1;
    std::size_t line = 1, col = 1;
    for (std::size_t i = 0; i < byte && i < text.size(); ++i) {
      if (text[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    std::string what = e.what();
    auto pos = what.find("syntax error");
    if (pos != std::string::npos) what = what.substr(pos);
    throw InputError({{"", "", source + ": malformed JSON at line " + std::to_string(line) +
                                   ", column " + std::to_string(col) + ": " + what}});
  }
}

Json parse_json_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError({{"", path, "cannot open file"}});
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_json_text(ss.str(), path);
}

std::string json_brief(const Json& j) {
  std::string s = j.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

ObjectReader::ObjectReader(const Json* j, std::string path, std::vector<InputIssue>& issues)
    : j_(j), path_(std::move(path)), issues_(issues) {
  if (j_ && !j_->is_object()) {
    issues_.push_back({path_, json_brief(*j_), "must be a JSON object"});
    j_ = nullptr;
  }
}

std::string ObjectReader::child_path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

bool ObjectReader::has(const std::string& key) const { return j_ && j_->contains(key); }

const Json* ObjectReader::raw(const std::string& key) {
  known_.insert(key);
  if (!has(key)) return nullptr;
  return &(*j_)[key];
}

void ObjectReader::issue(const std::string& key, const std::string& message) {
  const Json* v = (j_ && j_->contains(key)) ? &(*j_)[key] : nullptr;
  issues_.push_back({child_path(key), v ? json_brief(*v) : "", message});
}

void ObjectReader::issue_value(const std::string& key, const Json& value,
                               const std::string& message) {
  issues_.push_back({child_path(key), json_brief(value), message});
}

double ObjectReader::number(const std::string& key, double fallback) {
  const Json* v = raw(key);
  if (!v) return fallback;
  if (!v->is_number()) {
    issue(key, "must be a number");
    return fallback;
  }
  double x = v->get<double>();
  if (!std::isfinite(x)) {
    issue(key, "must be finite");
    return fallback;
  }
  return x;
}

std::optional<double> ObjectReader::optional_number(const std::string& key) {
  if (!has(key)) {
    known_.insert(key);
    return std::nullopt;
  }
  return number(key, 0.0);
}

std::int64_t ObjectReader::integer(const std::string& key, std::int64_t fallback) {
  const Json* v = raw(key);
  if (!v) return fallback;
  if (v->is_number_integer() || v->is_number_unsigned()) return v->get<std::int64_t>();
  if (v->is_number_float()) {
    double x = v->get<double>();
    if (std::isfinite(x) && x == std::floor(x) && std::fabs(x) < 9e15)
      return static_cast<std::int64_t>(x);
  }
  issue(key, "must be an integer");
  return fallback;
}

std::string ObjectReader::string(const std::string& key, const std::string& fallback) {
  const Json* v = raw(key);
  if (!v) return fallback;
  if (!v->is_string()) {
    issue(key, "must be a string");
    return fallback;
  }
  return v->get<std::string>();
}

void ObjectReader::finish() {
  if (!j_) return;
  for (auto it = j_->begin(); it != j_->end(); ++it) {
    if (!known_.count(it.key()))
      issues_.push_back({child_path(it.key()), json_brief(it.value()), "unknown key"});
  }
}

}  // namespace pipeflow
