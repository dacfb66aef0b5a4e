"""The Python module against the CLI (docs/python.md): simulate equals `simulate --out`, runs()
equals `query --format json`, series and maps equal `export`, bad input raises the CLI's lines,
the GIL is released while engines step, and Ctrl-C during run() checkpoints so that a second
run() ends as an uninterrupted campaign."""
import json
import math
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import pipeflow
from common import SCENE, cli, error_lines, interrupt, long_scene, python_env, read_csv, scene, write_json

TIMING = {"wall_seconds", "setup_seconds", "particle_steps_per_second"}


def test_simulate_equals_cli_out_files(tmp_path):
    path = write_json(tmp_path / "scene.json", SCENE)
    cli("simulate", path, "--out", tmp_path / "out", "--quiet", "--set", "initial.seed=3")
    r = pipeflow.simulate(str(path), set={"initial.seed": 3})
    out = tmp_path / "out"
    for csv in ("timeseries.csv", "onsets.csv"):
        t = read_csv(out / csv)
        for c in t.columns:
            np.testing.assert_array_equal(r["series"][c], t[c].to_numpy(float), err_msg=c)
    for name, m in r["maps"].items():
        t = read_csv(out / f"{name}.csv")  # 7 significant digits, as the file writes a map
        axis = "rho2" if name.startswith("radial_") else "z"
        np.testing.assert_allclose(m["data"], t.iloc[:, 1:].to_numpy(float), rtol=1e-6, atol=1e-30, err_msg=name)
        np.testing.assert_allclose(m["time"], t["time"].to_numpy(float), rtol=1e-6)
        np.testing.assert_allclose(m[axis], [float(c.split("=")[1]) for c in t.columns[1:]], rtol=1e-6)
    assert set(r["maps"]) == {"density_s0", "radial_s0"}
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary) == set(r["summary"])
    assert {k: v for k, v in summary.items() if k not in TIMING} == \
        {k: v for k, v in r["summary"].items() if k not in TIMING}
    assert json.loads((out / "scene.json").read_text()) == r["scene"]
    # The same scene as a dict, with the override as a --set string: the same bits.
    d = json.loads(json.dumps(SCENE))
    d["initial"] = {"seed": 3}
    r2 = pipeflow.simulate(d, set=["time.duration=0.1"], threads=2)
    for c, v in r["series"].items():
        np.testing.assert_array_equal(r2["series"][c], v, err_msg=c)


def test_simulate_releases_the_gil():
    finished = threading.Event()
    worker = threading.Thread(target=lambda: (pipeflow.simulate(long_scene(duration=0.2, transient=0.05)), finished.set()))
    ticks = 0
    worker.start()
    while not finished.is_set() and worker.is_alive():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    # Held, the main thread would not run while the engine steps (a few ticks at most).
    assert finished.is_set() and ticks > 50, ticks


def test_ctrl_c_stops_simulate(tmp_path):
    script = tmp_path / "simulate.py"
    script.write_text("import json, sys, pipeflow\nprint('started', flush=True)\n"
                      "pipeflow.simulate(json.loads(sys.argv[1]))\nprint('finished')\n")
    p = subprocess.Popen([sys.executable, script, json.dumps(long_scene(duration=2.0))], env=python_env(), text=True,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert p.stdout.readline() == "started\n"
    t0 = time.monotonic()
    code, err = interrupt(p, lambda: time.monotonic() > t0 + 0.5)
    # Stopped at the next sample, long before the run's 2e6 steps (several seconds) were over.
    assert code != 0 and "KeyboardInterrupt" in err and time.monotonic() - t0 < 3, (code, err)


def test_bad_scene_raises_the_cli_lines(tmp_path):
    bad = {"volume_fraction": 2, "pipe": {"aspect_ratio": 0.5, "length": -1}, "material": {"friction": -1}}
    p = cli("simulate", write_json(tmp_path / "bad.json", bad), check=False)
    assert p.returncode == 2
    lines = error_lines(p.stderr)
    assert len(lines) == 4
    with pytest.raises(pipeflow.InputError) as e:
        pipeflow.simulate(bad)
    assert str(e.value).splitlines() == lines
    assert isinstance(e.value, ValueError)
    p = cli("simulate", write_json(tmp_path / "ok.json", SCENE), "--set", "time.duration=-1", check=False)
    with pytest.raises(pipeflow.InputError) as e:
        pipeflow.simulate(SCENE, set={"time.duration": -1})
    assert p.returncode == 2 and str(e.value).splitlines() == error_lines(p.stderr)


def test_bad_spec_raises_the_cli_lines(tmp_path):
    spec = {"name": "bad", "base": SCENE, "grid": {"volume_fraction": [0.2, 0.9]}, "extra": 1}
    p = cli("run", write_json(tmp_path / "bad.json", spec), "--db", tmp_path / "bad.sqlite", check=False)
    assert p.returncode == 2 and error_lines(p.stderr)
    with pytest.raises(pipeflow.InputError) as e:
        pipeflow.run(spec, tmp_path / "bad2.sqlite")
    assert str(e.value).splitlines() == error_lines(p.stderr)
    assert not (tmp_path / "bad2.sqlite").exists()


SPEC = {"name": "py-grid", "base": SCENE,
        "grid": {"volume_fraction": [0.15, 0.25], "initial.seed": [1, 2]}}


@pytest.fixture(scope="module")
def grid_db(tmp_path_factory):
    db = tmp_path_factory.mktemp("grid") / "grid.sqlite"
    report = pipeflow.run(SPEC, db, threads=2)
    assert report["done"] == 4 and report["failed"] == 0
    return db


def same(a, b):
    """A DataFrame cell against a JSON value: NaN and None both stand for SQL's NULL."""
    if b is None:
        return a is None or (isinstance(a, float) and math.isnan(a))
    return a == b


def test_runs_equal_query_json(grid_db):
    q = json.loads(cli("query", "--db", grid_db, "--format", "json").stdout)
    df = pipeflow.Results(grid_db).runs()
    assert len(df) == len(q) == 4
    assert set(df.columns) == set(q[0])
    assert {"run_id", "volume_fraction", "initial.seed", "state", "mass_flux_mean", "regime_name"} <= set(df.columns)
    for row, ref in zip(df.to_dict("records"), q):
        for k, v in ref.items():
            assert same(row[k], v), (k, row[k], v)
    assert (df.state == "done").all()
    with pytest.raises(pipeflow.InputError, match=r"^campaign = nope: no such campaign in "):
        pipeflow.Results(grid_db).runs("nope")
    p = json.loads(cli("query", "--db", grid_db, "--sql", "SELECT * FROM point_results", "--format", "json").stdout)
    points = pipeflow.Results(grid_db).points()
    assert len(points) == len(p) > 0
    for row, ref in zip(points.to_dict("records"), p):
        assert all(same(row[k], v) for k, v in ref.items())


def test_series_and_maps_equal_export(grid_db, tmp_path):
    res = pipeflow.Results(grid_db)
    run_id = res.runs().run_id[1]
    cli("export", "--db", grid_db, "--run", run_id, "--out", tmp_path)
    series = res.series(run_id)
    t = read_csv(tmp_path / "timeseries.csv")
    assert set(series) == set(t.columns) and "onsets_grain_s0" in series
    for c in t.columns:
        np.testing.assert_array_equal(series[c], t[c].to_numpy(float), err_msg=c)
    maps = res.maps(run_id)
    assert set(maps) == {"density_s0", "radial_s0"}
    for name, m in maps.items():
        t = read_csv(tmp_path / f"{name}.csv")
        np.testing.assert_allclose(m["data"], t.iloc[:, 1:].to_numpy(float), rtol=1e-6, atol=1e-30, err_msg=name)
        np.testing.assert_allclose(m["time"], t["time"].to_numpy(float), rtol=1e-6)
        assert m["data"].dtype == np.float32 and m["data"].shape == (len(t), len(t.columns) - 1)
    with pytest.raises(pipeflow.InputError):
        res.series("0000000000")


RUNNER = """
import json, sys
import pipeflow
pipeflow.run(json.load(open(sys.argv[1])), sys.argv[2], threads=1)
"""


def test_ctrl_c_during_run_then_resume(tmp_path):
    spec = {"name": "py-interrupt", "base": long_scene(), "grid": {"initial.seed": [1, 2]}}
    spec_path = write_json(tmp_path / "spec.json", spec)
    db = tmp_path / "run.sqlite"
    (tmp_path / "runner.py").write_text(RUNNER)
    p = subprocess.Popen([sys.executable, tmp_path / "runner.py", spec_path, db], env=python_env(),
                         stderr=subprocess.PIPE, text=True)

    def under_way():
        try:
            return bool((pipeflow.Results(db).runs().state == "running").any())
        except (pipeflow.InputError, RuntimeError):  # not there yet, or being created
            return False

    code, err = interrupt(p, lambda: under_way() and (time.sleep(1.5) or True))
    assert code != 0 and "KeyboardInterrupt" in err and "checkpointed" in err, err
    states = pipeflow.Results(db).runs().state.tolist()
    assert states.count("done") < 2 and "running" not in states, (states, err)
    assert int(cli("query", "--db", db, "--sql", "SELECT count(*) AS n FROM checkpoints",
                   "--format", "csv").stdout.split()[1]) >= 1, (states, err)
    report = pipeflow.run(spec, db, threads=1)  # continues from the checkpoints
    assert report["done"] == 2 - states.count("done") and report["interrupted"] == 0, (report, states, err)
    ref = tmp_path / "ref.sqlite"
    cli("run", spec_path, "--db", ref, "--threads", "1")
    a, b = pipeflow.Results(db), pipeflow.Results(ref)
    ra, rb = a.runs(), b.runs()
    assert ra.run_id.tolist() == rb.run_id.tolist() and (ra.state == "done").all()
    for run_id in ra.run_id:
        sa, sb = a.series(run_id), b.series(run_id)
        assert set(sa) == set(sb)
        for c in sa:
            np.testing.assert_array_equal(sa[c], sb[c], err_msg=c)
        for name, m in a.maps(run_id).items():
            np.testing.assert_array_equal(m["data"], b.maps(run_id)[name]["data"], err_msg=name)
    np.testing.assert_array_equal(ra.mass_flux_mean, rb.mass_flux_mean)


def test_phase_diagram_example(grid_db, tmp_path):
    """The example of docs/python.md draws its figure from runs()."""
    import os
    script = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "phase_diagram.py")
    out = tmp_path / "phase.png"
    p = subprocess.run([sys.executable, script, str(grid_db), "--x", "volume_fraction", "--y", "initial.seed",
                        "--out", str(out)], capture_output=True, text=True, env=python_env())
    assert p.returncode == 0, p.stderr
    assert "4 done runs, 4 cells" in p.stdout and out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
