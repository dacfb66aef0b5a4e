#include "engine/json_reader.hpp"

#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>

namespace pipeflow {

namespace {

/// Line and column (1-based) of byte offset `byte` in `text`.
std::string line_column(const std::string& text, std::size_t byte) {
  std::size_t line = 1, col = 1;
  for (std::size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

}  // namespace

Json parse_json_text(const std::string& text, const std::string& source) {
  // Duplicate keys: JSON parsers silently keep one of the values (nlohmann: the last), so
  // {"grid": {"volume_fraction": [..], "volume_fraction": [..]}} would quietly drop an axis.
  // A parser callback tracks the path of the value being read and reports every repeated key.
  struct Frame {
    bool object;
    std::set<std::string> keys;
    std::string key;        // object: the key being read
    std::size_t index = 0;  // array: the index of the element being read
  };
  std::vector<Frame> stack;
  std::vector<InputIssue> duplicates;
  // Path of the value being read ("grid.volume_fraction[2]"): every open container's key or index.
  auto path_here = [&stack] {
    std::string p;
    for (const Frame& f : stack) {
      if (!f.object) {
        p += '[';
        p += std::to_string(f.index);
        p += ']';
        continue;
      }
      if (!p.empty()) p += '.';
      p += f.key;
    }
    return p;
  };
  auto element_done = [&stack] {
    if (!stack.empty() && !stack.back().object) ++stack.back().index;
  };
  // Nesting depth: parsing is iterative, but copying, comparing and printing a document recurse
  // once per level, so 100,000 nested '[' crashed the program with a stack overflow. Scenes and
  // specs need fewer than 10 levels.
  constexpr std::size_t kMaxDepth = 100;
  auto open = [&](bool object) {
    if (stack.size() >= kMaxDepth)
      throw InputError({{path_here(), "",
                         source + ": JSON nested more than " + std::to_string(kMaxDepth) + " levels deep"}});
    stack.push_back({object, {}, {}, 0});
  };
  Json::parser_callback_t track = [&](int, Json::parse_event_t event, Json& parsed) {
    switch (event) {
      case Json::parse_event_t::object_start: open(true); break;
      case Json::parse_event_t::array_start: open(false); break;
      case Json::parse_event_t::key:
        if (!stack.empty()) {
          Frame& f = stack.back();
          f.key = parsed.get<std::string>();
          if (!f.keys.insert(f.key).second)
            duplicates.push_back({path_here(), "", source + ": duplicate key \"" + f.key +
                                                           "\": only one of its values would be used; remove the other"});
        }
        break;
      case Json::parse_event_t::object_end:
      case Json::parse_event_t::array_end:
        if (!stack.empty()) stack.pop_back();
        element_done();
        break;
      case Json::parse_event_t::value: element_done(); break;
    }
    return true;
  };
  Json doc;
  try {
    doc = Json::parse(text, track);
  } catch (const Json::parse_error& e) {
    // e.byte is 1-based offset of the failing character; turn it into line and column.
    std::size_t byte = e.byte == 0 ? 0 : e.byte - 1;
    std::string what = e.what();
    auto pos = what.find("syntax error");
    if (pos != std::string::npos) what = what.substr(pos);
    throw InputError({{"", "", source + ": malformed JSON at " + line_column(text, byte) + ": " + what}});
  } catch (const Json::out_of_range& e) {
    // A number literal beyond double range (e.g. 1e400) is an out_of_range, not a parse_error,
    // and carries no position: locate the literal it quotes to give line and column all the same.
    std::string what = e.what();
    std::string where;
    const auto q1 = what.find('\''), q2 = what.rfind('\'');
    if (q1 != std::string::npos && q2 > q1) {
      const auto at = text.find(what.substr(q1 + 1, q2 - q1 - 1));
      if (at != std::string::npos) where = " at " + line_column(text, at);
    }
    auto pos = what.find("number overflow");
    if (pos != std::string::npos) what = what.substr(pos);
    throw InputError({{"", "", source + ": malformed JSON" + where + ": " + what +
                                   " (beyond the range of a double)"}});
  }
  if (!duplicates.empty()) throw InputError(std::move(duplicates));
  return doc;
}

Json parse_json_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError({{"", path, "cannot open file"}});
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_json_text(ss.str(), path);
}

void set_json_path(Json& doc, const std::string& path, const Json& value) {
  Json* node = &doc;
  std::size_t start = 0;
  while (true) {
    const auto dot = path.find('.', start);
    const std::string part = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!node->is_object()) *node = Json::object();
    if (dot == std::string::npos) {
      (*node)[part] = value;
      return;
    }
    node = &(*node)[part];
    start = dot + 1;
  }
}

std::string json_brief(const Json& j) {
  // replace: a string set with --set may hold invalid UTF-8, which dump() would otherwise throw on.
  std::string s = j.dump(-1, ' ', false, Json::error_handler_t::replace);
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
  // An unsigned literal above INT64_MAX would wrap to a negative value in get<std::int64_t>().
  if (v->is_number_unsigned() && v->get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX)) {
    issue(key, "must be an integer below 2^63");
    return fallback;
  }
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
