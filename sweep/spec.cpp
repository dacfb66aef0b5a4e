#include "sweep/spec.hpp"

#include "sweep/refine_spec.hpp"
#include "sweep/replicate_spec.hpp"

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

namespace {
/// Bytes of the SHA-256 digest a run id keeps: 10 bytes, 20 hex digits, 80 bits. Two different
/// scenes share an id with probability about n^2 / 2^81 among n runs: 4e-13 for a million runs,
/// while the id stays short enough to type and to read in a log line.
constexpr unsigned kRunIdBytes = 10;
}  // namespace

std::string run_id(const Scene& scene) {
  const std::string text = canonical_text(scene);
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  EVP_Digest(text.data(), text.size(), digest, &len, EVP_sha256(), nullptr);
  static const char* hex = "0123456789abcdef";
  std::string id;
  for (unsigned int i = 0; i < kRunIdBytes; ++i) {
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

/// The campaign's name: non-empty, and usable as a file name (it names the results file).
void read_name(ObjectReader& top, Campaign& c) {
  c.name = top.string("name", "");
  if (c.name.empty()) top.issue("name", "a campaign needs a non-empty name");
  for (char ch : c.name)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_' || ch == '.')) {
      top.issue("name", "use letters, digits, '-', '_' and '.' only (it names the results file)");
      break;
    }
}

/// The base scene as written; {} when absent or not an object (which is reported).
Json read_base(ObjectReader& top) {
  const Json* base = top.raw("base");
  if (!base) return Json::object();
  if (!base->is_object()) {
    top.issue("base", "must be a scene object");
    return Json::object();
  }
  return *base;
}

/// The zip axes: one block {...} (group 0), or a list of blocks [{...}, ...] (group g each).
/// Returns whether "zip" is a list, whose axes are then named zip[g].path in messages.
bool read_zip(ObjectReader& top, std::vector<Axis>& axes, std::vector<InputIssue>& issues) {
  const Json* zip = top.raw("zip");
  if (!zip) return false;
  if (!zip->is_array()) {
    read_axes(zip, "zip", 0, axes, issues);
    return false;
  }
  for (std::size_t g = 0; g < zip->size(); ++g)
    read_axes(&(*zip)[g], "zip[" + std::to_string(g) + "]", static_cast<int>(g), axes, issues);
  return true;
}

/// The exclude entries: partial assignments whose keys must be axes of the grid or zip.
std::vector<Json> read_excludes(ObjectReader& top, const std::vector<Axis>& axes, std::vector<InputIssue>& issues) {
  std::vector<Json> excludes;
  const Json* ex = top.raw("exclude");
  if (!ex) return excludes;
  if (!ex->is_array()) {
    top.issue("exclude", "must be a list of partial assignments {\"path\": value, ...}");
    return excludes;
  }
  for (std::size_t k = 0; k < ex->size(); ++k) {
    const Json& e = (*ex)[k];
    const std::string p = "exclude[" + std::to_string(k) + "]";
    if (!e.is_object() || e.empty()) {
      issues.push_back({p, brief(e), "must be a non-empty object of axis paths and values"});
      continue;
    }
    for (auto it = e.begin(); it != e.end(); ++it) {
      bool known = false;
      for (const auto& a : axes) known |= a.path == it.key();
      if (!known) issues.push_back({p + "." + it.key(), brief(it.value()), "not an axis of the grid or zip"});
    }
    excludes.push_back(e);
  }
  return excludes;
}

/// What the top level of a spec holds beyond the Campaign's own fields.
struct SpecBlocks {
  Json base;                 ///< the base scene as written ({} if absent or not an object)
  bool zip_is_list = false;  ///< "zip": [{...}, ...]: its axes are named zip[g].path in messages
  std::vector<Json> excludes;
};

/// Reads the top level of the spec (name, description, base, grid and zip axes, excludes) into c
/// and the returned blocks; every problem of form goes into issues, unknown keys last.
SpecBlocks read_spec(const Json& spec, Campaign& c, std::vector<InputIssue>& issues) {
  ObjectReader top(&spec, "", issues);
  read_name(top, c);
  c.description = top.string("description", "");
  SpecBlocks blocks;
  blocks.base = read_base(top);
  read_axes(top.raw("grid"), "grid", -1, c.axes, issues);
  blocks.zip_is_list = read_zip(top, c.axes, issues);
  blocks.excludes = read_excludes(top, c.axes, issues);
  read_refine_block(top.raw("refine"), c.axes, issues);  // kept in c.spec; refine_of(c) reads it
  read_replicates_block(top.raw("replicates"), c.axes, issues);  // likewise: replicates_of(c.spec)
  top.finish();
  return blocks;
}

/// The base alone must be a valid scene: its problems go into issues, named base.*. Returns the
/// same problems in the words of a run that inherits them (unprefixed): each is reported once, as
/// base.*, and not blamed on a grid value.
std::set<std::string> check_base(const Json& base, std::vector<InputIssue>& issues) {
  std::set<std::string> base_messages;
  try {
    scene_from_json(base, "base");
  } catch (const InputError& e) {
    issues.insert(issues.end(), e.issues().begin(), e.issues().end());
    try {
      scene_from_json(base);
    } catch (const InputError& unprefixed) {
      for (const auto& i : unprefixed.issues()) base_messages.insert(i.text());
    }
  }
  return base_messages;
}

/// The dimensions of the grid: each product axis is one, each zip block is one (its lists move
/// together, one row per value index). Product axes come first, then the zip blocks in order.
struct Dimensions {
  std::vector<std::vector<std::size_t>> members;  ///< per dimension: indices into Campaign::axes
  std::vector<std::size_t> sizes;                 ///< per dimension: its number of values
};

Dimensions dimensions_of(const std::vector<Axis>& axes) {
  Dimensions dims;
  for (std::size_t i = 0; i < axes.size(); ++i) {
    const Axis& a = axes[i];
    if (a.zip_group < 0) {
      dims.members.push_back({i});
      dims.sizes.push_back(a.values.size());
    }
  }
  std::map<int, std::size_t> group_dim;
  for (std::size_t i = 0; i < axes.size(); ++i) {
    const Axis& a = axes[i];
    if (a.zip_group < 0) continue;
    auto it = group_dim.find(a.zip_group);
    if (it == group_dim.end()) {
      group_dim[a.zip_group] = dims.members.size();
      dims.members.push_back({i});
      dims.sizes.push_back(a.values.size());
    } else {
      dims.members[it->second].push_back(i);
    }
  }
  return dims;
}

/// Refuses a grid of more than kMaxRuns points before enumerating it.
void check_grid_size(const Dimensions& dims) {
  double total = 1;
  for (auto s : dims.sizes) total *= static_cast<double>(s);
  if (total > static_cast<double>(kMaxRuns))
    throw InputError({{"grid", std::to_string(static_cast<long long>(total)) + " runs",
                       "grid too large to be meant: more than " + std::to_string(kMaxRuns) +
                           " runs; split it into several campaigns"}});
}

using PointValues = std::vector<std::pair<std::string, Json>>;  // axis path -> value, in dimension order

/// The axis values at one grid point (index: a value index per dimension).
PointValues point_values(const std::vector<Axis>& axes, const Dimensions& dims, const std::vector<std::size_t>& index) {
  PointValues values;
  for (std::size_t d = 0; d < dims.members.size(); ++d)
    for (std::size_t ai : dims.members[d]) values.emplace_back(axes[ai].path, axes[ai].values[index[d]]);
  return values;
}

/// Whether some exclude entry matches the point (every path of the entry has its value there).
/// Every entry is tried, so that matches counts each entry's matches.
bool is_excluded(const PointValues& values, const std::vector<Json>& excludes, std::vector<std::size_t>& matches) {
  bool any = false;
  for (std::size_t k = 0; k < excludes.size(); ++k) {
    const Json& e = excludes[k];
    bool all = true;
    for (auto it = e.begin(); it != e.end() && all; ++it) {
      bool match = false;
      for (const auto& [p, v] : values)
        if (p == it.key()) match = same_value(v, it.value());
      all = match;
    }
    if (all) ++matches[k];
    any |= all;
  }
  return any;
}

/// Steps index to the next grid point, last dimension fastest; false when the first dimension
/// wraps (every point has been visited).
bool next_point(std::vector<std::size_t>& index, const std::vector<std::size_t>& sizes) {
  bool carry = true;
  for (std::size_t d = index.size(); carry && d > 0; --d) {
    if (++index[d - 1] < sizes[d - 1]) carry = false;
    else index[d - 1] = 0;
  }
  return !carry;
}

/// The run of a scene document (throws InputError when the scene is invalid).
CampaignRun run_of(const Json& doc, const PointValues& values) {
  CampaignRun r;
  r.scene = scene_from_json(doc);
  r.params = scene_to_json(r.scene);
  r.run_id = run_id(r.scene);
  r.grid_values = values;
  return r;
}

/// An invalid grid point: its value indices and its own problems (those not the base's).
struct BadPoint {
  std::vector<std::size_t> index;
  std::string point;  ///< "path=value, ..." for messages
  std::vector<std::string> messages;
};

BadPoint bad_point(const std::vector<std::size_t>& index, const PointValues& values, const InputError& e,
                   const std::set<std::string>& base_messages) {
  BadPoint b{index, "", {}};
  for (const auto& [p, v] : values) b.point += (b.point.empty() ? "" : ", ") + p + "=" + brief(v);
  for (const auto& i : e.issues())
    if (!base_messages.count(i.text())) b.messages.push_back(i.text());
  return b;
}

/// What enumerating the grid found besides its runs: what assign_problems needs.
struct Enumeration {
  std::vector<BadPoint> bad;                 ///< invalid points with problems of their own
  std::vector<std::size_t> exclude_matches;  ///< per exclude entry: the points it matched
  std::vector<std::map<std::size_t, std::size_t>> points_with;  ///< per dimension: value -> points kept
};

/// Enumerates the grid (the product of its dimensions), drops the excluded points (c.excluded)
/// and makes a run of every other point (c.runs, once per run id). Each point is validated as a
/// whole, so that a value valid only in some combinations - e.g. a zip row - is judged by its
/// combinations.
Enumeration enumerate_grid(Campaign& c, const Dimensions& dims, const SpecBlocks& blocks,
                           const std::set<std::string>& base_messages) {
  Enumeration e;
  e.exclude_matches.assign(blocks.excludes.size(), 0);
  e.points_with.resize(dims.members.size());
  std::set<std::string> seen_ids;
  std::vector<std::size_t> index(dims.members.size(), 0);
  do {
    const PointValues values = point_values(c.axes, dims, index);
    if (is_excluded(values, blocks.excludes, e.exclude_matches)) {
      ++c.excluded;
    } else {
      for (std::size_t d = 0; d < dims.members.size(); ++d) ++e.points_with[d][index[d]];
      Json doc = blocks.base;
      for (const auto& [p, v] : values) set_json_path(doc, p, v);
      try {
        CampaignRun r = run_of(doc, values);
        if (seen_ids.insert(r.run_id).second) c.runs.push_back(std::move(r));
      } catch (const InputError& err) {
        BadPoint b = bad_point(index, values, err, base_messages);
        if (!b.messages.empty()) e.bad.push_back(std::move(b));
      }
    }
  } while (next_point(index, dims.sizes));
  return e;
}

/// The issue that names one value of a dimension by its place in the spec.
InputIssue value_issue(const std::vector<Axis>& axes, const std::vector<std::size_t>& members, std::size_t value,
                       bool zip_is_list, const std::string& message) {
  const Axis& a = axes[members[0]];
  const std::string block = a.zip_group < 0 ? "grid"
                            : zip_is_list   ? "zip[" + std::to_string(a.zip_group) + "]"
                                            : "zip";
  if (members.size() == 1)
    return {block + "." + a.path + "[" + std::to_string(value) + "]", brief(a.values[value]), message};
  // A zip row of several lists: name the row and all its values, not just the first list's
  // value (which need not be the one at fault).
  std::string row;
  for (std::size_t ai : members)
    row += (row.empty() ? "(" : ", ") + axes[ai].path + "=" + brief(axes[ai].values[value]);
  return {block + " row " + std::to_string(value), row + ")", message};
}

/// A problem shared by every (non-excluded) point with one axis value, and by no point with
/// another value of that axis, is that value's problem, named by its place in the spec (and
/// recorded in reported). (Grouped by dimension and value first: a pairwise scan of values
/// against points took 90 s for a 100,000-point grid.)
void blame_values(const Campaign& c, const Dimensions& dims, const Enumeration& e, bool zip_is_list,
                  std::set<std::string>& reported, std::vector<InputIssue>& issues) {
  for (std::size_t d = 0; d < dims.members.size(); ++d) {
    std::map<std::size_t, std::map<std::string, std::size_t>> count;  // value -> message -> points
    std::map<std::string, std::size_t> values_with;                   // message -> values it occurs at
    for (const auto& b : e.bad)
      for (const auto& m : std::set<std::string>(b.messages.begin(), b.messages.end()))
        if (++count[b.index[d]][m] == 1) ++values_with[m];
    for (const auto& [value, per_message] : count)
      for (const auto& [m, k] : per_message) {
        // (at: every invalid point was counted in points_with.)
        if (k != e.points_with[d].at(value) || values_with[m] != 1 || reported.count(m)) continue;
        issues.push_back(value_issue(c.axes, dims.members[d], value, zip_is_list, m));
        reported.insert(m);
      }
  }
}

/// Every problem of the grid, each assigned to the place in the spec that causes it: a value
/// (blame_values), else one grid point that has it; then the exclude entries that exclude nothing.
/// A large grid can have a distinct problem at every point: the first kMaxShown are kept.
void assign_problems(const Campaign& c, const Dimensions& dims, const Enumeration& e, const SpecBlocks& blocks,
                     std::vector<InputIssue>& issues) {
  std::set<std::string> reported;
  blame_values(c, dims, e, blocks.zip_is_list, reported, issues);
  for (const auto& b : e.bad)
    for (const auto& m : b.messages)
      if (reported.insert(m).second) issues.push_back({"grid point (" + b.point + ")", "", m});
  // An exclude entry that matches no grid point excludes nothing: a value or combination that is
  // not in the grid (a typo, or a point since removed from it).
  for (std::size_t k = 0; k < blocks.excludes.size(); ++k)
    if (e.exclude_matches[k] == 0)
      issues.push_back({"exclude[" + std::to_string(k) + "]", brief(blocks.excludes[k]),
                        "matches no grid point (no value or combination of the grid has it), so it excludes nothing"});
  constexpr std::size_t kMaxShown = 50;
  if (issues.size() > kMaxShown) {
    const std::size_t more = issues.size() - kMaxShown;
    issues.resize(kMaxShown);
    issues.push_back({"spec", "", "... and " + std::to_string(more) + " more problems like these (not shown)"});
  }
}

}  // namespace

Campaign campaign_from_json(const Json& spec) {
  // A spec of the wrong form is refused before any scene is read; the base's problems and the
  // grid's are then reported together.
  std::vector<InputIssue> issues;
  Campaign c;
  c.spec = spec;
  const SpecBlocks blocks = read_spec(spec, c, issues);
  if (!issues.empty()) throw InputError(std::move(issues));
  const std::set<std::string> base_messages = check_base(blocks.base, issues);
  const Dimensions dims = dimensions_of(c.axes);
  check_grid_size(dims);
  const Enumeration e = enumerate_grid(c, dims, blocks, base_messages);
  assign_problems(c, dims, e, blocks, issues);
  if (!issues.empty()) throw InputError(std::move(issues));
  if (c.runs.empty()) throw InputError({{"exclude", "", "every grid point is excluded: the campaign has no runs"}});
  return c;
}

Campaign load_campaign(const std::string& path) { return campaign_from_json(parse_json_file(path)); }

}  // namespace pipeflow
