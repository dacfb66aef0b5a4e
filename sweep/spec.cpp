#include "sweep/spec.hpp"

#include <openssl/evp.h>

#include <cctype>
#include <cmath>
#include <set>
#include <sstream>

namespace pipeflow {

std::string canonical_text(const Scene& scene) {
  Json j = {{"schema", kRunIdSchema}, {"scene", scene_to_json(scene)}};
  // nlohmann::json keeps object keys sorted and prints doubles as the shortest round-trip text.
  return j.dump();
}

std::string run_id(const Scene& scene) {
  const std::string text = canonical_text(scene);
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  EVP_Digest(text.data(), text.size(), digest, &len, EVP_sha256(), nullptr);
  static const char* hex = "0123456789abcdef";
  std::string id;
  for (unsigned int i = 0; i < 10; ++i) {
    id += hex[digest[i] >> 4];
    id += hex[digest[i] & 15];
  }
  return id;
}

namespace {

/// JSON values compared as the scene would read them: numbers by value.
bool same_value(const Json& a, const Json& b) {
  if (a.is_number() && b.is_number()) return a.get<double>() == b.get<double>();
  if (a.type() != b.type() && !(a.is_number() && b.is_number())) return false;
  if (a.is_object()) {
    if (a.size() != b.size()) return false;
    for (auto it = a.begin(); it != a.end(); ++it)
      if (!b.contains(it.key()) || !same_value(it.value(), b[it.key()])) return false;
    return true;
  }
  if (a.is_array()) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (!same_value(a[i], b[i])) return false;
    return true;
  }
  return a == b;
}

std::string brief(const Json& j) { return json_brief(j); }

/// Reads one block of axes ({"path": [values...]}); zip_group >= 0 marks a zip block.
void read_axes(const Json* block, const std::string& where, int zip_group, std::vector<Axis>& axes,
               std::vector<InputIssue>& issues) {
  if (!block) return;
  if (!block->is_object()) {
    issues.push_back({where, brief(*block), "must be an object mapping scene paths to lists of values"});
    return;
  }
  std::size_t length = 0;
  bool first = true;
  for (auto it = block->begin(); it != block->end(); ++it) {
    const std::string p = where + "." + it.key();
    if (!it.value().is_array()) {
      issues.push_back({p, brief(it.value()), "must be a list of values"});
      continue;
    }
    if (it.value().empty()) {
      issues.push_back({p, "[]", "empty axis: a grid axis needs at least one value"});
      continue;
    }
    if (zip_group >= 0) {
      if (!first && it.value().size() != length)
        issues.push_back({p, std::to_string(it.value().size()) + " values",
                          "zip lists vary together and must have equal lengths (" + std::to_string(length) + " before)"});
      length = it.value().size();
      first = false;
    }
    for (const auto& other : axes)
      if (other.path == it.key())
        issues.push_back({p, "", "duplicate axis: \"" + it.key() + "\" is already varied elsewhere in the spec"});
    Axis a{it.key(), {}, zip_group};
    for (const auto& v : it.value()) a.values.push_back(v);
    axes.push_back(std::move(a));
  }
}

}  // namespace

Campaign campaign_from_json(const Json& spec) {
  std::vector<InputIssue> issues;
  Campaign c;
  c.spec = spec;
  ObjectReader top(&spec, "", issues);
  c.name = top.string("name", "");
  if (c.name.empty()) top.issue("name", "a campaign needs a non-empty name");
  for (char ch : c.name)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_' || ch == '.')) {
      top.issue("name", "use letters, digits, '-', '_' and '.' only (it names the results file)");
      break;
    }
  c.description = top.string("description", "");
  const Json* base_ptr = top.raw("base");
  Json base = base_ptr ? *base_ptr : Json::object();
  if (base_ptr && !base_ptr->is_object()) {
    top.issue("base", "must be a scene object");
    base = Json::object();
  }
  read_axes(top.raw("grid"), "grid", -1, c.axes, issues);
  bool zip_is_list = false;  // "zip": [{...}, ...]: its axes are named zip[g].path in messages
  if (const Json* zip = top.raw("zip")) {
    if (zip->is_array()) {
      zip_is_list = true;
      for (std::size_t g = 0; g < zip->size(); ++g)
        read_axes(&(*zip)[g], "zip[" + std::to_string(g) + "]", static_cast<int>(g), c.axes, issues);
    } else {
      read_axes(zip, "zip", 0, c.axes, issues);
    }
  }
  std::vector<Json> excludes;
  if (const Json* ex = top.raw("exclude")) {
    if (!ex->is_array()) {
      top.issue("exclude", "must be a list of partial assignments {\"path\": value, ...}");
    } else {
      for (std::size_t k = 0; k < ex->size(); ++k) {
        const Json& e = (*ex)[k];
        const std::string p = "exclude[" + std::to_string(k) + "]";
        if (!e.is_object() || e.empty()) {
          issues.push_back({p, brief(e), "must be a non-empty object of axis paths and values"});
          continue;
        }
        for (auto it = e.begin(); it != e.end(); ++it) {
          bool known = false;
          for (const auto& a : c.axes) known |= a.path == it.key();
          if (!known) issues.push_back({p + "." + it.key(), brief(it.value()), "not an axis of the grid or zip"});
        }
        excludes.push_back(e);
      }
    }
  }
  top.finish();
  if (!issues.empty()) throw InputError(std::move(issues));

  // The base alone must be a valid scene (paths prefixed "base").
  std::set<std::string> base_messages;  // the base's problems as a run reports them (no prefix)
  try {
    scene_from_json(base, "base");
  } catch (const InputError& e) {
    issues.insert(issues.end(), e.issues().begin(), e.issues().end());
    // Runs inheriting a problem from the base report it again, unprefixed: it is reported once,
    // as base.*, and not blamed on a grid value.
    try {
      scene_from_json(base);
    } catch (const InputError& unprefixed) {
      for (const auto& i : unprefixed.issues()) base_messages.insert(i.text());
    }
  }
  // Enumerate: product over the product axes and the zip groups (each group one "axis" of rows).
  std::vector<std::vector<std::size_t>> dims;  // per dimension: axis indices that move together
  std::vector<std::size_t> sizes;
  for (std::size_t i = 0; i < c.axes.size(); ++i) {
    const Axis& a = c.axes[i];
    if (a.zip_group < 0) {
      dims.push_back({i});
      sizes.push_back(a.values.size());
    }
  }
  std::map<int, std::size_t> group_dim;
  for (std::size_t i = 0; i < c.axes.size(); ++i) {
    const Axis& a = c.axes[i];
    if (a.zip_group < 0) continue;
    auto it = group_dim.find(a.zip_group);
    if (it == group_dim.end()) {
      group_dim[a.zip_group] = dims.size();
      dims.push_back({i});
      sizes.push_back(a.values.size());
    } else {
      dims[it->second].push_back(i);
    }
  }
  double total = 1;
  for (auto s : sizes) total *= static_cast<double>(s);
  if (total > static_cast<double>(kMaxRuns))
    throw InputError({{"grid", std::to_string(static_cast<long long>(total)) + " runs",
                       "grid too large to be meant: more than " + std::to_string(kMaxRuns) +
                           " runs; split it into several campaigns"}});

  std::vector<std::size_t> index(dims.size(), 0);
  std::set<std::string> seen_ids;
  // Invalid grid points: their indices and their problems (validated after enumeration, so that
  // a value valid only in some combinations - e.g. a zip row - is judged by its combinations).
  struct Bad {
    std::vector<std::size_t> index;
    std::string point;
    std::vector<std::string> messages;
  };
  std::vector<Bad> bad;
  std::vector<std::size_t> exclude_matches(excludes.size(), 0);
  std::vector<std::map<std::size_t, std::size_t>> points_with(dims.size());  // dim -> value -> count
  while (true) {
    std::vector<std::pair<std::string, Json>> values;
    for (std::size_t d = 0; d < dims.size(); ++d)
      for (std::size_t ai : dims[d]) values.emplace_back(c.axes[ai].path, c.axes[ai].values[index[d]]);
    bool excluded = false;
    for (std::size_t k = 0; k < excludes.size(); ++k) {
      const Json& e = excludes[k];
      bool all = true;
      for (auto it = e.begin(); it != e.end() && all; ++it) {
        bool match = false;
        for (const auto& [p, v] : values)
          if (p == it.key()) match = same_value(v, it.value());
        all = match;
      }
      if (all) ++exclude_matches[k];
      excluded |= all;
    }
    if (excluded) {
      ++c.excluded;
    } else {
      for (std::size_t d = 0; d < dims.size(); ++d) ++points_with[d][index[d]];
      Json doc = base;
      for (const auto& [p, v] : values) set_json_path(doc, p, v);
      try {
        CampaignRun r;
        r.scene = scene_from_json(doc);
        r.params = scene_to_json(r.scene);
        r.run_id = run_id(r.scene);
        r.grid_values = values;
        if (seen_ids.insert(r.run_id).second) c.runs.push_back(std::move(r));
      } catch (const InputError& e) {
        Bad b{index, "", {}};
        for (const auto& [p, v] : values) b.point += (b.point.empty() ? "" : ", ") + p + "=" + brief(v);
        for (const auto& i : e.issues())
          if (!base_messages.count(i.text())) b.messages.push_back(i.text());
        if (!b.messages.empty()) bad.push_back(std::move(b));
      }
    }
    // Next grid point, last dimension fastest; done when the first dimension wraps.
    bool carry = true;
    for (std::size_t d = dims.size(); carry && d > 0; --d) {
      if (++index[d - 1] < sizes[d - 1]) carry = false;
      else index[d - 1] = 0;
    }
    if (carry) break;
  }
  // A problem shared by every (non-excluded) point with one axis value, and by no point with
  // another value of that axis, is that value's problem, named by its place in the spec; any other
  // problem is reported once, with one grid point. (Grouped by dimension and value first: a
  // pairwise scan of values against points took 90 s for a 100,000-point grid.)
  std::set<std::string> reported;
  for (std::size_t d = 0; d < dims.size(); ++d) {
    std::map<std::size_t, std::map<std::string, std::size_t>> count;  // value -> message -> points
    std::map<std::string, std::size_t> values_with;                   // message -> values it occurs at
    for (const auto& b : bad)
      for (const auto& m : std::set<std::string>(b.messages.begin(), b.messages.end()))
        if (++count[b.index[d]][m] == 1) ++values_with[m];
    for (const auto& [value, per_message] : count)
      for (const auto& [m, k] : per_message) {
        if (k != points_with[d][value] || values_with[m] != 1 || reported.count(m)) continue;
        const Axis& a = c.axes[dims[d][0]];
        const std::string block = a.zip_group < 0 ? "grid"
                                  : zip_is_list   ? "zip[" + std::to_string(a.zip_group) + "]"
                                                  : "zip";
        if (dims[d].size() == 1) {
          issues.push_back({block + "." + a.path + "[" + std::to_string(value) + "]", brief(a.values[value]), m});
        } else {
          // A zip row of several lists: name the row and all its values, not just the first list's
          // value (which need not be the one at fault).
          std::string row;
          for (std::size_t ai : dims[d])
            row += (row.empty() ? "(" : ", ") + c.axes[ai].path + "=" + brief(c.axes[ai].values[value]);
          issues.push_back({block + " row " + std::to_string(value), row + ")", m});
        }
        reported.insert(m);
      }
  }
  for (const auto& b : bad)
    for (const auto& m : b.messages)
      if (reported.insert(m).second) issues.push_back({"grid point (" + b.point + ")", "", m});
  // An exclude entry that matches no grid point excludes nothing: a value or combination that is
  // not in the grid (a typo, or a point since removed from it).
  for (std::size_t k = 0; k < excludes.size(); ++k)
    if (exclude_matches[k] == 0)
      issues.push_back({"exclude[" + std::to_string(k) + "]", brief(excludes[k]),
                        "matches no grid point (no value or combination of the grid has it), so it excludes nothing"});
  // A large grid can have a distinct problem at every point: show the first ones, not 100,000 lines.
  constexpr std::size_t kMaxShown = 50;
  if (issues.size() > kMaxShown) {
    const std::size_t more = issues.size() - kMaxShown;
    issues.resize(kMaxShown);
    issues.push_back({"spec", "", "... and " + std::to_string(more) + " more problems like these (not shown)"});
  }
  if (!issues.empty()) throw InputError(std::move(issues));
  if (c.runs.empty()) throw InputError({{"exclude", "", "every grid point is excluded: the campaign has no runs"}});
  return c;
}

Campaign load_campaign(const std::string& path) { return campaign_from_json(parse_json_file(path)); }

}  // namespace pipeflow
