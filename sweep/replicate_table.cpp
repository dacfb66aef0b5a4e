#include "sweep/replicate_table.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace pipeflow {
namespace {

std::string key_text(const db::Value& v) {
  if (std::holds_alternative<std::nullptr_t>(v)) return "n";
  if (auto* i = std::get_if<std::int64_t>(&v)) return "i" + std::to_string(*i);
  if (auto* d = std::get_if<double>(&v)) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "d%.17g", *d);
    return buf;
  }
  return "s" + std::get<std::string>(v);
}

double number_of(const db::Value& v) {
  if (auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  if (auto* d = std::get_if<double>(&v)) return *d;
  return std::numeric_limits<double>::quiet_NaN();
}

db::Value number_or_null(double x) { return std::isfinite(x) ? db::Value{x} : db::Value{nullptr}; }

}  // namespace

db::Table aggregate_seeds(const db::Table& runs, const std::string& seed_axis, const std::string& result,
                          const replicates::Rule& rule) {
  const auto col = [&](const std::string& n) {
    return static_cast<std::size_t>(std::find(runs.columns.begin(), runs.columns.end(), n) - runs.columns.begin());
  };
  const std::size_t seed = col(seed_axis), state = col("state"), res = col(result);
  db::Table out;
  for (std::size_t c = 0; c < runs.columns.size(); ++c)
    if (c != seed) out.columns.push_back(runs.columns[c]);
  for (const char* extra : {kSeedRuns, kSeedCount}) out.columns.push_back(extra);
  out.columns.push_back(result + "_seed_stderr");
  out.columns.push_back(result + "_seed_stderr_rel");
  out.columns.push_back(kSeedTargetMet);

  std::vector<std::vector<std::size_t>> groups;
  std::map<std::string, std::size_t> group_of;
  for (std::size_t r = 0; r < runs.rows.size(); ++r) {
    std::string key;
    for (std::size_t c = 1; c < state && c < runs.columns.size(); ++c)
      if (c != seed) key += key_text(runs.rows[r][c]) + "\x1f";
    auto [it, fresh] = group_of.emplace(key, groups.size());
    if (fresh) groups.emplace_back();
    groups[it->second].push_back(r);
  }
  for (const auto& g : groups) {
    std::vector<std::size_t> done;
    for (auto r : g)
      if (std::get_if<std::string>(&runs.rows[r][state]) && std::get<std::string>(runs.rows[r][state]) == db::kDone)
        done.push_back(r);
    std::vector<db::Value> row;
    for (std::size_t c = 0; c < runs.columns.size(); ++c) {
      if (c == seed) continue;
      if (c <= state) {
        row.push_back(c == state && !done.empty() ? db::Value{std::string(db::kDone)} : runs.rows[g.front()][c]);
        continue;
      }
      std::vector<double> xs;
      for (auto r : done)
        if (std::isfinite(number_of(runs.rows[r][c]))) xs.push_back(number_of(runs.rows[r][c]));
      if (xs.empty()) {
        row.push_back(nullptr);
      } else if (runs.columns[c] == "regime") {  // a code: the most common one
        std::map<double, int> count;
        for (double x : xs) ++count[x];
        double best = count.begin()->first;
        for (const auto& [x, k] : count)
          if (k > count[best]) best = x;
        row.push_back(best);
      } else {
        row.push_back(replicates::stats_of(xs).mean);
      }
    }
    std::vector<double> values;
    if (res < runs.columns.size())
      for (auto r : done)
        if (std::isfinite(number_of(runs.rows[r][res]))) values.push_back(number_of(runs.rows[r][res]));
    const replicates::Stats s = replicates::stats_of(values);
    row.push_back(static_cast<std::int64_t>(g.size()));
    row.push_back(static_cast<std::int64_t>(s.n));
    row.push_back(number_or_null(s.error));
    row.push_back(number_or_null(s.error_rel));
    row.push_back(static_cast<std::int64_t>(replicates::target_met(s, rule) ? 1 : 0));
    out.rows.push_back(std::move(row));
  }
  return out;
}

}  // namespace pipeflow
