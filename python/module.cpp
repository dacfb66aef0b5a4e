// _pipeflow: the C++ side of the Python module (python/pipeflow/__init__.py wraps it). A thin
// layer: every call goes to the library function the CLI command of the same job calls
// (run_scene, Reader::campaign_table, Reader::series/maps, register_decided_runs,
// run_campaign_rounds); only the conversion to Python objects is here.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <csignal>
#include <filesystem>
#include <optional>

#include "db/reader.hpp"
#include "engine/json_reader.hpp"
#include "engine/scene.hpp"
#include "engine/scene_error.hpp"
#include "sweep/campaign_rounds.hpp"
#include "sweep/results_file.hpp"
#include "sweep/run_driver.hpp"
#include "sweep/run_results.hpp"
#include "sweep/run_table.hpp"
#include "sweep/scene_run.hpp"
#include "sweep/scheduler.hpp"
#include "sweep/spec.hpp"

namespace py = pybind11;
using namespace pipeflow;

namespace {

py::object value_of(const db::Value& v) {
  if (std::holds_alternative<std::nullptr_t>(v)) return py::none();
  if (auto* i = std::get_if<std::int64_t>(&v)) return py::int_(*i);
  if (auto* d = std::get_if<double>(&v)) return py::float_(*d);
  return py::str(std::get<std::string>(v));
}

/// A table as (columns, rows), rows as lists of Python values (pandas is built in Python).
py::tuple table_of(const db::Table& t) {
  py::list rows;
  for (const auto& row : t.rows) {
    py::list r;
    for (const auto& v : row) r.append(value_of(v));
    rows.append(r);
  }
  return py::make_tuple(t.columns, rows);
}

py::dict series_of(const std::vector<db::SeriesColumn>& series) {
  py::dict out;
  for (const auto& c : series)
    out[py::str(c.name)] = py::array_t<double>(static_cast<py::ssize_t>(c.values.size()), c.values.data());
  return out;
}

/// Each map with its axes: time [s] per row, bin centres per column (z [m], or rho^2 [m^2] for radial_s<k>).
py::dict maps_of(const std::vector<db::SpaceTimeMap>& maps) {
  py::dict out;
  for (const auto& m : maps) {
    py::array_t<float> data({static_cast<py::ssize_t>(m.rows), static_cast<py::ssize_t>(m.cols)});
    std::copy(m.data.begin(), m.data.end(), data.mutable_data());
    py::array_t<double> time(m.rows), bins(m.cols);
    for (int i = 0; i < m.rows; ++i) time.mutable_at(i) = m.t0 + i * m.dt;
    for (int j = 0; j < m.cols; ++j) bins.mutable_at(j) = m.z0 + j * m.dz;
    const bool radial = m.name.rfind("radial_", 0) == 0;
    py::dict d;
    d["data"] = data;
    d["time"] = time;
    d[radial ? "rho2" : "z"] = bins;
    d["t0"] = m.t0, d["dt"] = m.dt, d["z0"] = m.z0, d["dz"] = m.dz;
    out[py::str(m.name)] = d;
  }
  return out;
}

/// Scene (or spec) JSON: a file when `is_path`, else the text of a document.
Json document(const std::string& text_or_path, bool is_path, const std::string& source) {
  return is_path ? parse_json_file(text_or_path) : parse_json_text(text_or_path, source);
}

py::object json_to_python(const Json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

/// pipeflow.simulate: run_scene as `simulate` runs it, its results as the store would keep them.
py::dict simulate(const std::string& scene_text, bool is_path, const std::vector<std::string>& assignments,
                  int threads) {
  Json doc = document(scene_text, is_path, "scene");
  for (const auto& a : assignments) apply_assignment(doc, a);
  const Scene scene = scene_from_json(doc);
  RunHooks hooks;
  SchedulerOptions opt;
  opt.threads = threads;
  hooks.threads = engine_threads(opt);
  std::optional<db::RunResults> results;
  hooks.on_end = [&](const SceneRunner& r) { results = results_of(r, scene); };
  bool interrupted = false;
  // Ctrl-C: Python's handler only notes the signal; it is looked at between samples, with the GIL.
  hooks.stop = [&interrupted] {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) interrupted = true;
    return interrupted;
  };
  std::optional<RunOutcome> run;
  {
    py::gil_scoped_release nogil;
    tbb::global_control allow(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(hooks.threads));
    tbb::task_arena arena(hooks.threads);
    run.emplace(arena.execute([&] { return run_scene(scene, hooks); }));
  }
  if (interrupted) throw py::error_already_set();
  py::dict out;
  out["summary"] = json_to_python(summary_to_json(run->summary));
  out["scene"] = json_to_python(scene_to_json(scene));
  out["series"] = series_of(results->series);
  out["maps"] = maps_of(results->maps);
  py::dict scalars;
  for (const auto& [k, v] : results->scalars) scalars[py::str(k)] = v;
  out["results"] = scalars;
  return out;
}

/// pipeflow.run: what `pipeflow run SPEC --db DB` does, with Ctrl-C as the CLI handles it.
py::dict run(const std::string& spec_text, bool is_path, std::string db, int threads, double checkpoint_every,
             long max_runs) {
  const Campaign c = campaign_from_json(document(spec_text, is_path, "spec"));  // validated before anything is written
  if (db.empty()) db = default_results_file(c.name);
  auto lock = lock_results(db);
  {
    db::Store store = create_results(db);
    register_decided_runs(store, c);
  }
  SchedulerOptions opt;
  opt.threads = threads;
  opt.checkpoint_every = checkpoint_every;
  opt.max_runs = max_runs;
  // The CLI's handlers while the engines run (first Ctrl-C: checkpoint and stop; second: quit),
  // Python's again afterwards.
  struct sigaction old_int {}, old_term {};
  sigaction(SIGINT, nullptr, &old_int);
  sigaction(SIGTERM, nullptr, &old_term);
  clear_stop_requests();
  install_stop_handlers();
  SchedulerReport r;
  std::exception_ptr failure;
  {
    py::gil_scoped_release nogil;
    try {
      r = run_campaign_rounds(db, c.name, opt);
    } catch (...) {
      failure = std::current_exception();
    }
  }
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  const bool stopped = stop_requested();
  clear_stop_requests();
  if (failure) std::rethrow_exception(failure);
  if (stopped || r.interrupted > 0) {
    PyErr_SetString(PyExc_KeyboardInterrupt, ("pipeflow.run stopped: the runs were checkpointed; run it again (or "
                                              "`pipeflow resume --db " + db + "`) to continue").c_str());
    throw py::error_already_set();
  }
  py::dict out;
  out["database"] = db, out["campaign"] = c.name, out["done"] = r.done, out["failed"] = r.failed;
  out["interrupted"] = r.interrupted, out["skipped"] = r.skipped, out["unsaved"] = r.unsaved;
  return out;
}

db::Reader open_reader(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError({{"path", path, "no such results database"}});
  return db::Reader::open(path);
}

}  // namespace

PYBIND11_MODULE(_pipeflow, m) {
  m.doc() = "pipeflow's C++ libraries (use the pipeflow package, which wraps this)";
  m.attr("version") = PIPEFLOW_VERSION;
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      // The CLI's lines without its "error: " prefix: one "PATH = VALUE: reason" per problem.
      std::string text;
      for (const auto& i : e.issues()) text += (text.empty() ? "" : "\n") + i.text();
      input_error(text.c_str());
    }
  });
  m.def("simulate", &simulate, py::arg("scene"), py::arg("is_path"), py::arg("assignments"), py::arg("threads"));
  m.def("run", &run, py::arg("spec"), py::arg("is_path"), py::arg("db"), py::arg("threads"),
        py::arg("checkpoint_every"), py::arg("max_runs"));
  py::class_<db::Reader>(m, "Reader")
      .def(py::init(&open_reader), py::arg("path"))
      .def("campaigns", &db::Reader::campaigns)
      .def("resolve_campaign", [](const db::Reader& r, const std::string& name) {
        return resolve_campaign(r, name, r.path(), false, "campaign");
      })
      .def("run_table", [](const db::Reader& r, const std::string& c) { return table_of(campaign_run_table(r, c)); })
      .def("query", [](const db::Reader& r, const std::string& sql) { return table_of(r.query(sql)); })
      .def("point_results", [](const db::Reader& r) { return table_of(r.point_results()); })
      .def("series", [](const db::Reader& r, const std::string& id) { return series_of(r.series(id)); })
      .def("maps", [](const db::Reader& r, const std::string& id) { return maps_of(r.maps(id)); })
      .def("run_state", [](const db::Reader& r, const std::string& id) -> py::object {
        const auto info = r.run(id);
        return info ? py::object(py::str(info->state)) : py::object(py::none());
      });
}
