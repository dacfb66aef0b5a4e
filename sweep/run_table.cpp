#include "sweep/run_table.hpp"

#include <algorithm>

#include "analysis/regime.hpp"

namespace pipeflow {

db::Table with_regime_names(db::Table t) {
  const auto it = std::find(t.columns.begin(), t.columns.end(), "regime");
  if (it == t.columns.end()) return t;
  const auto k = static_cast<std::size_t>(it - t.columns.begin());
  t.columns.insert(t.columns.begin() + static_cast<std::ptrdiff_t>(k + 1), "regime_name");
  for (auto& row : t.rows) {
    db::Value name = nullptr;
    if (const double* d = std::get_if<double>(&row[k]))
      if (auto r = analysis::regime_from_code(*d)) name = std::string(analysis::regime_name(*r));
    row.insert(row.begin() + static_cast<std::ptrdiff_t>(k + 1), name);
  }
  return t;
}

db::Table campaign_run_table(const db::Reader& store, const std::string& campaign) {
  return with_regime_names(store.campaign_table(campaign));
}

}  // namespace pipeflow
