#include "cli/plot_data.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <sstream>

#include "analysis/fundamental.hpp"
#include "analysis/regime.hpp"
#include "cli/common.hpp"
#include "sweep/refine_runs.hpp"  // kRefineRoundAxis
#include "sweep/replicate_spec.hpp"
#include "sweep/replicate_table.hpp"

#include "engine/json_reader.hpp"
#include "engine/scene.hpp"
#include "engine/scene_error.hpp"

namespace pipeflow {

int CampaignData::column(const std::string& n) const {
  for (std::size_t i = 0; i < table.columns.size(); ++i)
    if (table.columns[i] == n) return static_cast<int>(i);
  return -1;
}

std::vector<std::string> CampaignData::metrics() const {
  std::vector<std::string> out;
  const int st = column("state");
  for (std::size_t i = static_cast<std::size_t>(st + 1); i < table.columns.size(); ++i) out.push_back(table.columns[i]);
  return out;
}

CampaignData load_campaign_data(const db::Reader& store, const std::string& name, const std::string& db_path) {
  CampaignData c;
  c.name = resolve_campaign(store, name, db_path);
  c.axes = store.campaign_axes(c.name);
  c.table = store.campaign_table(c.name);
  const auto text = store.campaign_spec(c.name);
  c.spec = text ? Json::parse(*text, nullptr, false) : Json();
  const auto seed = std::find(c.axes.begin(), c.axes.end(), kSeedAxis);
  if (seed != c.axes.end() && !c.spec.is_discarded()) {
    if (const auto reps = replicates_of(c.spec)) {
      c.table = aggregate_seeds(c.table, kSeedAxis, reps->result, reps->rule);
      c.axes.erase(seed);
    }
  }
  for (const auto& r : store.runs(c.name)) {
    c.params[r.run_id] = r.params_json;
    c.stop_reason[r.run_id] = r.stop_reason;
  }
  return c;
}

/// "none", "helix 50 mm", "helix 10 mm x 2 starts", "rings 10 mm" (pitch or spacing), "random 522" (count) or "random 10 %" (coverage).
std::string texture_text(const Json& t) {
  const std::string kind = t.value("kind", "none");
  if (kind == "random") {
    char r[64];
    if (t.contains("count")) std::snprintf(r, sizeof r, "random %g", t.value("count", 0.0));
    else std::snprintf(r, sizeof r, "random %g %%", 100 * t.value("coverage", 0.0));
    return r;
  }
  if (kind != "helix" && kind != "rings") return kind;
  char buf[96];
  std::snprintf(buf, sizeof buf, "%s %g mm", kind.c_str(), 1e3 * t.value("pitch", Texture{}.pitch));
  std::string s = buf;
  if (kind == "helix" && t.value("starts", 1) > 1) s += " x " + std::to_string(t.value("starts", 1)) + " starts";
  return s;
}

std::string value_label(const db::Value& v) {
  char buf[64];
  if (std::holds_alternative<std::nullptr_t>(v)) return "";
  if (auto* i = std::get_if<std::int64_t>(&v)) return std::to_string(*i);
  if (auto* d = std::get_if<double>(&v)) {
    std::snprintf(buf, sizeof buf, "%g", *d);
    return buf;
  }
  const std::string& s = std::get<std::string>(v);
  if (s.empty() || (s[0] != '{' && s[0] != '[')) return s;
  try {
    const Json j = Json::parse(s);
    if (!j.is_object()) return s;
    if (j.contains("kind") && j["kind"].is_string()) return texture_text(j);  // a wall texture
    std::string out = j.contains("kind") && j["kind"].is_string() ? j["kind"].get<std::string>() : "";
    for (const auto& [k, x] : j.items()) {
      if (k == "kind") continue;
      out += (out.empty() ? "" : " ") + k + "=" + (x.is_string() ? x.get<std::string>() : x.dump());
    }
    return out;
  } catch (const std::exception&) {
    return s;
  }
}

double value_number(const db::Value& v) {
  if (auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  if (auto* d = std::get_if<double>(&v)) return *d;
  return kNaN;
}

double cell_number(const CampaignData& c, std::size_t row, const std::string& column) {
  const int k = c.column(column);
  if (k < 0) return kNaN;
  return value_number(c.table.rows[row][static_cast<std::size_t>(k)]);
}

namespace {
std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}
}  // namespace

Selection select_runs(const CampaignData& c, const std::vector<std::pair<std::string, std::string>>& used,
                      const std::vector<std::string>& where) {
  for (const auto& [option, path] : used)
    if (std::find(c.axes.begin(), c.axes.end(), path) == c.axes.end())
      throw InputError({{option, path, "not a grid axis of campaign " + c.name + " (axes: " + join(c.axes) + ")"}});
  std::vector<std::pair<std::string, std::string>> filters;
  for (const auto& w : where) {
    const auto eq = w.find('=');
    if (eq == std::string::npos) throw InputError({{"--where", w, "expected PATH=VALUE"}});
    const std::string path = w.substr(0, eq);
    if (std::find(c.axes.begin(), c.axes.end(), path) == c.axes.end())
      throw InputError({{"--where", w, "'" + path + "' is not a grid axis of campaign " + c.name + " (axes: " + join(c.axes) + ")"}});
    filters.emplace_back(path, w.substr(eq + 1));
  }
  Selection s;
  for (std::size_t r = 0; r < c.table.rows.size(); ++r) {
    bool keep = true;
    for (const auto& [path, want] : filters) {
      const auto& v = c.table.rows[r][static_cast<std::size_t>(c.column(path))];
      const double num = value_number(v);
      char* end = nullptr;
      const double w = std::strtod(want.c_str(), &end);
      const bool numeric_match = std::isfinite(num) && end && *end == '\0' && !want.empty() &&
                                 std::fabs(num - w) <= 1e-9 * std::max(1.0, std::fabs(w));
      const bool text_match = value_label(v) == want ||
                              (std::holds_alternative<std::string>(v) && std::get<std::string>(v) == want);
      if (!numeric_match && !text_match) keep = false;
    }
    if (keep) s.rows.push_back(r);
  }
  if (s.rows.empty() && !filters.empty()) {
    std::string have;
    for (const auto& [path, want] : filters) {
      std::set<std::string> values;
      for (const auto& row : c.table.rows) values.insert(value_label(row[static_cast<std::size_t>(c.column(path))]));
      have += (have.empty() ? "" : "; ") + path + ": " + join(std::vector<std::string>(values.begin(), values.end()));
    }
    throw InputError({{"--where", join(where), "no run of campaign " + c.name + " matches (values: " + have + ")"}});
  }
  for (const auto& axis : c.axes) {
    const auto k = static_cast<std::size_t>(c.column(axis));
    std::vector<std::pair<double, std::string>> numeric;
    std::vector<std::string> text;
    bool all_numeric = true;
    for (auto r : s.rows) {
      const auto& v = c.table.rows[r][k];
      const std::string l = value_label(v);
      if (std::find(text.begin(), text.end(), l) == text.end()) {
        text.push_back(l);
        numeric.emplace_back(value_number(v), l);
        all_numeric = all_numeric && std::isfinite(value_number(v));
      }
    }
    if (all_numeric) {
      std::sort(numeric.begin(), numeric.end());
      text.clear();
      for (const auto& [n, l] : numeric) text.push_back(l);
    }
    s.levels[axis] = text;
  }
  for (const auto& axis : c.axes) {
    const bool is_used = std::any_of(used.begin(), used.end(), [&](const auto& u) { return u.second == axis; });
    // refine_round records which round chose a point, not a parameter: the points of different
    // rounds differ in the refined axes already (docs/campaigns.md "Refinement").
    if (axis == kRefineRoundAxis) continue;
    if (!is_used && s.levels[axis].size() > 1)
      throw InputError({{"--where", axis, "axis " + axis + " has " + std::to_string(s.levels[axis].size()) +
                                              " values (" + join(s.levels[axis]) + ") in the selection; fix one with --where " +
                                              axis + "=VALUE or use it as --facet"}});
  }
  return s;
}

std::string axis_title(const std::string& path) {
  static const std::map<std::string, std::string> known = {
      {"volume_fraction", "volume fraction phi [-]"},
      {"pipe.aspect_ratio", "aspect ratio D/d [-]"},
      {"pipe.length", "pipe length L [m]"},
      {"pipe.texture", "wall texture"},
      {"pipe.texture.pitch", "texture pitch lambda [m]"},
      {"pipe.texture.kind", "texture kind"},
      {"material.restitution", "restitution e [-]"},
      {"material.friction", "friction mu [-]"},
      {"material.young_modulus", "Young's modulus Y [Pa]"},
      {"time.dt", "time step [s]"},
      {"initial.seed", "initial seed"}};
  auto it = known.find(path);
  return it != known.end() ? it->second : path;
}

std::string axis_words(const std::string& path) {
  const std::string t = axis_title(path);
  return t.substr(0, t.find(" ["));
}

std::string metric_words(const std::string& name) {
  static const std::map<std::string, std::string> words = {
      {"mass_flux_mean", "mass flux"}, {"mass_flux_stderr", "error of the mass flux"},
      {"mass_flux_final", "final mass flux"}, {"flux_trend", "flux trend"},
      {"flux_trend_relative", "relative flux change over the window"}, {"bulk_speed", "bulk speed"},
      {"line_mass_density", "line mass density"}, {"wave_speed", "density-wave speed"},
      {"wave_coherence", "density-wave coherence"}, {"wave_amplitude", "density-wave amplitude"},
      {"regime", "flow regime"}, {"vfd", "volume fraction difference (VFD)"},
      {"vfd_over_floor", "VFD over its random-mixture floor"},
      {"lacey_over_floor", "Lacey variance over its random value"}, {"lacey_index", "Lacey mixing index"},
      {"radial_segregation", "radial segregation index S_r"},
      {"core_share_over_random", "small grains' core share over its random value"},
      {"texture_frequency", "texture collision frequency"}};
  auto it = words.find(name);
  return it != words.end() ? it->second : name;
}

std::string phase_what(const std::string& metric, const std::string& x, const std::string& y) {
  return metric_words(metric) + " over " + axis_words(x) + " and " + axis_words(y);
}

std::string metric_title(const std::string& name) {
  static const std::map<std::string, std::string> units = {
      {"mass_flux_mean", "kg/s"}, {"mass_flux_stderr", "kg/s"}, {"mass_flux_final", "kg/s"},
      {"flux_trend", "kg/s per s"}, {"flux_trend_relative", "-"}, {"bulk_speed", "m/s"},
      {"line_mass_density", "kg/m"}, {"wave_speed", "m/s, + = with the flow"}, {"wave_coherence", "-"},
      {"wave_amplitude", "-"}, {"wave_noise_ratio", "-"}, {"vfd", "-"}, {"vfd_final", "-"}, {"vfd_random", "-"},
      {"lacey_index", "-"}, {"texture_frequency", "1/s"}, {"texture_contacts_per_grain", "-"},
      {"total_mass", "kg"}, {"sim_time", "s"}, {"max_overlap_ratio", "-"}, {"achieved_volume_fraction", "-"},
      {"regime", "0 jammed, 1 steady, 2 waves, 3 free fall"}, {"dissipation_a_n", "s"}};
  auto it = units.find(name);
  const std::string unit = it != units.end() ? it->second
                           : name.ends_with("_over_floor") || name.ends_with("_over_random") ? "-" : "";
  return unit.empty() ? metric_words(name) : metric_words(name) + " [" + unit + "]";
}


std::string fixed_text(const CampaignData& c, const Selection& s, const std::vector<std::string>& varying) {
  std::vector<std::string> parts;
  auto varies = [&](const std::string& p) { return std::find(varying.begin(), varying.end(), p) != varying.end(); };
  if (!s.rows.empty()) {
    const std::string id = std::get<std::string>(c.table.rows[s.rows.front()][0]);
    auto it = c.params.find(id);
    if (it != c.params.end()) {
      try {
        const Json j = Json::parse(it->second);
        char buf[160];
        if (j.contains("pipe")) {
          std::snprintf(buf, sizeof buf, "L = %g m", j["pipe"].value("length", 1.0));
          parts.push_back(buf);
          if (!varies("pipe.aspect_ratio")) {
            std::snprintf(buf, sizeof buf, "D/d = %g", j["pipe"].value("aspect_ratio", 0.0));
            parts.push_back(buf);
          }
        }
        if (!varies("volume_fraction") && j.contains("volume_fraction")) {
          std::snprintf(buf, sizeof buf, "phi = %g", j["volume_fraction"].get<double>());
          parts.push_back(buf);
        }
        if (j.contains("species") && j["species"].is_array()) {
          std::string sp;
          for (const auto& x : j["species"]) {
            std::snprintf(buf, sizeof buf, "%sd = %g mm (%g%%)", sp.empty() ? "" : " + ", 1e3 * x.value("diameter", 0.0),
                          100 * x.value("volume_share", 1.0));
            sp += buf;
          }
          parts.push_back(sp);
        }
        if (!varies("pipe.texture") && j.contains("pipe") && j["pipe"].contains("texture"))
          parts.push_back("texture " + texture_text(j["pipe"]["texture"]));
      } catch (const std::exception&) {
      }
    }
  }
  for (const auto& axis : c.axes) {
    if (varies(axis) || axis == "volume_fraction" || axis == "pipe.aspect_ratio" || axis == "pipe.texture") continue;
    const auto& l = s.levels.at(axis);
    if (l.size() == 1) parts.push_back(axis + " = " + l[0]);
  }
  std::string out;
  for (const auto& p : parts) out += (out.empty() ? "" : ", ") + p;
  return out.empty() ? out : "fixed: " + out;
}

std::string run_label(const CampaignData& c, std::size_t row, const std::string& axis) {
  return value_label(c.table.rows[row][static_cast<std::size_t>(c.column(axis))]);
}

bool is_done(const CampaignData& c, std::size_t row) {
  return std::get<std::string>(c.table.rows[row][static_cast<std::size_t>(c.column("state"))]) == db::kDone;
}

FundamentalTable fundamental_table(const CampaignData& c, const Selection& s, const std::string& x,
                                   const std::string& group, const std::string& facet_axis, const std::string& metric) {
  const std::string err = metric.size() > 5 && metric.substr(metric.size() - 5) == "_mean"
                              ? metric.substr(0, metric.size() - 5) + "_stderr" : "";
  FundamentalTable out;
  std::ostringstream table;
  table << "facet,group,phi,q,q_stderr,line_mass_density,dq_dphi,c_kinematic,predicted_direction,wave_speed,regime\n";
  const auto facet_levels = facet_axis.empty() ? std::vector<std::string>{""} : s.levels.at(facet_axis);
  const auto group_levels = group.empty() ? std::vector<std::string>{""} : s.levels.at(group);
  for (const auto& fv : facet_levels) {
    plot::FundamentalFacet facet{facet_axis.empty() ? "" : facet_axis + " = " + fv, {}};
    for (const auto& gv : group_levels) {
      std::vector<analysis::FundamentalPoint> pts;
      std::map<double, std::size_t> row_of;
      for (auto r : s.rows) {
        if ((!facet_axis.empty() && run_label(c, r, facet_axis) != fv) || (!group.empty() && run_label(c, r, group) != gv)) continue;
        if (!is_done(c, r)) continue;
        const double phi = cell_number(c, r, x), q = cell_number(c, r, metric);
        double lambda = cell_number(c, r, "line_mass_density");
        if (!std::isfinite(lambda)) {  // results from before `analyze`: M / L from the scene
          const Json p = Json::parse(c.params.at(std::get<std::string>(c.table.rows[r][0])));
          lambda = cell_number(c, r, "total_mass") / p["pipe"].value("length", 1.0);
        }
        if (!std::isfinite(phi) || !std::isfinite(q)) continue;
        pts.push_back({phi, q, lambda});
        row_of[phi] = r;
      }
      if (pts.empty()) continue;
      plot::FundamentalLine line;
      line.label = group.empty() ? metric : axis_title(group).substr(0, axis_title(group).find(" [")) + " = " + gv;
      if (group == "pipe.aspect_ratio") line.label = "D/d = " + gv;
      line.rows = analysis::fundamental_diagram(pts);
      for (const auto& row : line.rows) {
        const std::size_t r = row_of.at(row.phi);
        line.q_err.push_back(err.empty() ? kNaN : cell_number(c, r, err));
        const auto reg = analysis::regime_from_code(cell_number(c, r, "regime"));
        const double w = cell_number(c, r, "wave_speed");
        line.wave_speed.push_back(w);
        line.waves.push_back(reg && *reg == analysis::Regime::DensityWaves);
        char buf[512];
        std::snprintf(buf, sizeof buf, "%s,%s,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%s,%.6g,%s\n", fv.c_str(), gv.c_str(), row.phi,
                      row.q, line.q_err.back(), row.lambda, row.dq_dphi, row.c_kin,
                      row.direction > 0 ? "forward" : row.direction < 0 ? "backward" : "none", w,
                      reg ? analysis::regime_name(*reg) : "");
        table << buf;
      }
      facet.lines.push_back(std::move(line));
    }
    out.facets.push_back(std::move(facet));
  }
  out.csv = table.str();
  return out;
}

}  // namespace pipeflow
