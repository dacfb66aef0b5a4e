// `pipeflow analyze`: recomputes the derived per-run results (docs/analysis.md) of done runs and
// stores them, one transaction per run (idempotent: the same names are replaced).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "analysis/regime.hpp"
#include "db/store.hpp"
#include "engine/scene_error.hpp"
#include "cli/commands.hpp"
#include "cli/common.hpp"
#include "sweep/derived_results.hpp"
#include "sweep/scene_run.hpp"

namespace pipeflow {

void add_analyze_command(CLI::App& app) {
  struct O { std::string db, campaign; std::vector<std::string> runs; bool json = false, quiet = false; };
  auto o = std::make_shared<O>();
  auto* cmd = app.add_subcommand(
      "analyze", "Recompute the derived results of done runs (flux trend, regime, wave speed, VFD, Lacey index, "
                 "texture frequency) and store them as scalar results");
  cmd->add_option("--db", o->db, "Results database")->required();
  cmd->add_option("--campaign", o->campaign, "Only the runs of this campaign (default: every done run)");
  cmd->add_option("--run", o->runs, "Only this run (repeatable)");
  cmd->add_flag("--json", o->json, "Print the computed values as JSON (run id -> name -> value)");
  cmd->add_flag("--quiet", o->quiet, "No progress lines on stderr");
  cmd->callback([o]() {
    db::Store store = open_results_to_write(o->db);
    resolve_campaign(store, o->campaign, o->db, true);
    std::vector<db::RunInfo> todo;
    if (!o->runs.empty()) {
      for (const auto& id : o->runs) todo.push_back(load_done_run(store, id, o->db, false).info);
    } else {
      todo = store.runs(o->campaign, db::kDone);
    }
    const auto t0 = std::chrono::steady_clock::now();
    auto last = t0;
    const bool live = !o->quiet;
    Json all = Json::object();
    std::map<std::string, long> regimes;
    for (std::size_t i = 0; i < todo.size(); ++i) {
      const auto& info = todo[i];
      const Scene scene = scene_from_json(parse_json_text(info.params_json, "run " + info.run_id));
      const auto values = analyze_stored_run(scene, store.series(info.run_id), store.maps(info.run_id),
                                             store.scalars(info.run_id), info.stop_reason);
      store.put_scalars(info.run_id, values);
      const auto reg = analysis::regime_from_code(values.at("regime"));
      ++regimes[reg ? analysis::regime_name(*reg) : "undetermined"];
      if (o->json) {
        Json j = Json::object();
        for (const auto& [k, v] : values) j[k] = std::isfinite(v) ? Json(v) : Json(nullptr);
        j["regime_name"] = reg ? analysis::regime_name(*reg) : "undetermined";
        all[info.run_id] = j;
      }
      const auto now = std::chrono::steady_clock::now();
      if (live && (std::chrono::duration<double>(now - last).count() > 1.0 || i + 1 == todo.size())) {
        last = now;
        const double spent = std::chrono::duration<double>(now - t0).count();
        const double per = spent / static_cast<double>(i + 1);
        std::fprintf(stderr, "pipeflow: analyzed %zu/%zu runs, ETA %s\n", i + 1, todo.size(),
                     eta_text(per * static_cast<double>(todo.size() - i - 1)).c_str());
      }
    }
    if (o->json) {
      std::cout << all.dump(2) << std::endl;
      return;
    }
    std::printf("analyzed %zu done runs in %s", todo.size(), o->db.c_str());
    if (!o->campaign.empty()) std::printf(" (campaign %s)", o->campaign.c_str());
    std::printf(":");
    for (const auto& [name, n] : regimes) std::printf(" %ld %s", n, name.c_str());
    std::printf("\n");
  });
}

}  // namespace pipeflow
