// Campaigns: registering a campaign with its axes and runs (Store), and reading the campaigns
// back (Reader). Grid values are path -> JSON text in the API and one JSON object per
// campaign-run link in the file (campaign_runs.grid_json).
#include <nlohmann/json.hpp>

#include "db/reader.hpp"
#include "db/sql_now.hpp"
#include "db/sqlite.hpp"
#include "db/store.hpp"

namespace pipeflow::db {
namespace {

using nlohmann::json;

std::string grid_object(const std::map<std::string, std::string>& values, const std::string& where) {
  json object = json::object();
  for (const auto& [path, text] : values) {
    try {
      object[path] = json::parse(text);
    } catch (const json::exception& e) {
      throw StoreError(where + ": grid value of '" + path + "' is not JSON (" + text + "): " + e.what());
    }
  }
  return object.dump();
}

}  // namespace

void Store::register_campaign(const std::string& name, const std::string& spec_json,
                              const std::vector<std::string>& axes, const std::vector<NewRun>& runs) {
  Database& db = this->db();
  const std::string where = db.path() + ": register_campaign '" + name + "'";
  // Everything that can be checked without the database, before taking the write lock.
  std::vector<std::string> grids;
  grids.reserve(runs.size());
  for (const auto& run : runs) grids.push_back(grid_object(run.grid_values, where + ", run '" + run.run_id + "'"));

  try {
    Transaction tx(db);
    Statement campaign(db,
                       "INSERT INTO campaigns (name, spec_json, created_at, updated_at) "
                       "VALUES (?1, ?2, " PF_NOW ", " PF_NOW ") "
                       "ON CONFLICT (name) DO UPDATE SET spec_json = excluded.spec_json, "
                       "updated_at = excluded.updated_at WHERE spec_json IS NOT excluded.spec_json");
    campaign.bind_text(1, name).bind_text(2, spec_json).run();

    Statement clear_axes(db, "DELETE FROM campaign_axes WHERE campaign = ?1");
    clear_axes.bind_text(1, name).run();
    Statement axis(db, "INSERT INTO campaign_axes (campaign, position, path) VALUES (?1, ?2, ?3)");
    for (std::size_t i = 0; i < axes.size(); ++i)
      axis.bind_text(1, name).bind_int64(2, static_cast<std::int64_t>(i)).bind_text(3, axes[i]).run();

    Statement run(db,
                  "INSERT INTO runs (run_id, params_json, created_at) VALUES (?1, ?2, " PF_NOW ") "
                  "ON CONFLICT (run_id) DO NOTHING");
    Statement link(db,
                   "INSERT INTO campaign_runs (campaign, run_id, position, grid_json) "
                   "VALUES (?1, ?2, ?3, ?4) ON CONFLICT (campaign, run_id) DO UPDATE SET "
                   "position = excluded.position, grid_json = excluded.grid_json");
    for (std::size_t i = 0; i < runs.size(); ++i) {
      run.bind_text(1, runs[i].run_id).bind_text(2, runs[i].params_json).run();
      link.bind_text(1, name)
          .bind_text(2, runs[i].run_id)
          .bind_int64(3, runs[i].position >= 0 ? runs[i].position : static_cast<std::int64_t>(i))
          .bind_text(4, grids[i])
          .run();
    }
    // Points the edited spec no longer has leave the campaign (their runs and results stay:
    // another campaign may share them, and re-adding the point finds them again).
    db.exec("CREATE TEMP TABLE IF NOT EXISTS pf_keep (run_id TEXT PRIMARY KEY)");
    db.exec("DELETE FROM pf_keep");
    Statement keep(db, "INSERT OR IGNORE INTO pf_keep (run_id) VALUES (?1)");
    for (const auto& r : runs) keep.bind_text(1, r.run_id).run();
    Statement prune(db, "DELETE FROM campaign_runs WHERE campaign = ?1 AND run_id NOT IN (SELECT run_id FROM pf_keep)");
    prune.bind_text(1, name).run();
    tx.commit();
  } catch (const StoreError& e) {
    throw StoreError(std::string(e.what()) + " (in register_campaign '" + name + "')");
  }
}

std::vector<std::string> Reader::campaigns() const {
  Statement st(db(), "SELECT name FROM campaigns ORDER BY name");
  std::vector<std::string> names;
  while (st.step()) names.push_back(st.column_text(0));
  return names;
}

std::vector<std::string> Reader::campaign_axes(const std::string& campaign) const {
  Statement st(db(), "SELECT path FROM campaign_axes WHERE campaign = ?1 ORDER BY position");
  st.bind_text(1, campaign);
  std::vector<std::string> paths;
  while (st.step()) paths.push_back(st.column_text(0));
  return paths;
}

std::optional<std::string> Reader::campaign_spec(const std::string& campaign) const {
  Statement st(db(), "SELECT spec_json FROM campaigns WHERE name = ?1");
  st.bind_text(1, campaign);
  if (!st.step()) return std::nullopt;
  return st.column_text(0);
}

std::vector<LevelCounts> Reader::runs_per_level(const std::string& campaign, const std::string& axis) const {
  // The axis path is one key of grid_json, dots and all: quoted as a JSON path member.
  Statement st(db(),
               "SELECT CAST(json_extract(cr.grid_json, ?2) AS INTEGER) AS level, count(*), sum(r.state = 'done') "
               "FROM campaign_runs AS cr JOIN runs AS r ON r.run_id = cr.run_id "
               "WHERE cr.campaign = ?1 AND json_type(cr.grid_json, ?2) IS NOT NULL GROUP BY level ORDER BY level");
  st.bind_text(1, campaign).bind_text(2, "$.\"" + axis + "\"");
  std::vector<LevelCounts> levels;
  while (st.step()) levels.push_back({st.column_int64(0), st.column_int64(1), st.column_int64(2)});
  return levels;
}

}  // namespace pipeflow::db
