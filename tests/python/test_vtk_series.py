"""ParaView time series (docs/output.md "Snapshots") read back by real readers: VTK 9's XML
reader (python3-vtk9) for every file, and ParaView's own PVD reader (pvpython) when installed.
`simulate --vtk-every`: times, points and fields against the run's own files; a campaign run with
output.vtk_every, interrupted and resumed: one collection without duplicates or gaps, the same
snapshots and results as an uninterrupted run, and the same results as without snapshots."""
import json
import shutil
import signal
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

import pipeflow
from common import BIN, cli, interrupt, long_scene, read_csv, scene, write_json

FIELDS = {"radius": 1, "species": 1, "id": 1, "velocity": 3, "angular_velocity": 3, "contact_count": 1}


def polydata(path):
    r = vtkXMLPolyDataReader()
    r.SetFileName(str(path))
    r.Update()
    d = r.GetOutput()
    assert r.GetErrorCode() == 0 and d.GetNumberOfPoints() > 0, path
    arrays = {d.GetPointData().GetArrayName(i): vtk_to_numpy(d.GetPointData().GetArray(i))
              for i in range(d.GetPointData().GetNumberOfArrays())}
    return vtk_to_numpy(d.GetPoints().GetData()), arrays, d


def collection(pvd):
    """[(time, file)] of a .pvd, in file order."""
    return [(float(e.get("timestep")), pvd.parent / e.get("file")) for e in ET.parse(pvd).getroot().iter("DataSet")]


PVPYTHON = """
import json, sys
from paraview import simple, servermanager
r = simple.PVDReader(FileName=sys.argv[1])
out = []
for t in r.TimestepValues:
    r.UpdatePipeline(t)
    d = servermanager.Fetch(r)
    out.append([t, d.GetNumberOfPoints(), sorted(d.GetPointData().GetArrayName(i) for i in range(d.GetPointData().GetNumberOfArrays()))])
print(json.dumps(out))
"""


def check_with_paraview(pvd, tmp_path, times, points):
    """ParaView's PVD reader sees the same time steps, points and fields (when pvpython is installed)."""
    pv = shutil.which("pvpython")
    if not pv:
        return
    script = tmp_path / "pv.py"
    script.write_text(PVPYTHON)
    p = subprocess.run([pv, "--force-offscreen-rendering", str(script), str(pvd)], capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stderr
    steps = json.loads(p.stdout.strip().splitlines()[-1])
    np.testing.assert_allclose([s[0] for s in steps], times, rtol=1e-12)
    assert all(s[1] == points and set(FIELDS) <= set(s[2]) for s in steps), steps


def test_simulate_series(tmp_path):
    out = tmp_path / "out"
    s = scene(dt=2e-6, duration=0.02, transient=0.005, sample_interval=0.001)  # 500 steps per sample
    cli("simulate", write_json(tmp_path / "scene.json", s), "--out", out, "--vtk-every", 1000, "--quiet")
    summary = json.loads((out / "summary.json").read_text())
    steps, n = summary["steps"], summary["particles"]
    entries = collection(out / "vtk" / "grains.pvd")
    times = [k * 1000 * 2e-6 for k in range(steps // 1000 + 1)]
    np.testing.assert_allclose([t for t, _ in entries], times, rtol=1e-12, atol=1e-15)
    assert [f.name for _, f in entries] == [pipeflow_name(t) for t in times]
    ts = read_csv(out / "timeseries.csv")
    initial = read_csv(out / "initial.csv")
    for k, (t, f) in enumerate(entries):
        x, a, _ = polydata(f)
        assert x.shape == (n, 3) and {k: v.shape[1] if v.ndim == 2 else 1 for k, v in a.items()} == FIELDS
        np.testing.assert_array_equal(a["id"], np.arange(n))
        np.testing.assert_array_equal(a["radius"], initial.radius)  # points in id order, the initial file's order
        np.testing.assert_array_equal(a["species"], initial.species)
        if k == 0:
            np.testing.assert_array_equal(x, initial[["x", "y", "z"]].to_numpy())
            np.testing.assert_array_equal(a["velocity"], initial[["vx", "vy", "vz"]].to_numpy())
        else:  # a sample time: every contact counts once for each grain it touches, the wall's once
            row = ts[np.isclose(ts.time, t, rtol=1e-12)].iloc[0]
            assert a["contact_count"].sum() == 2 * row.pair_contacts + row.wall_contacts + row.texture_contacts
            assert np.all(np.abs(x[:, 2] - 0.025) <= 0.025) and np.all(np.hypot(x[:, 0], x[:, 1]) < 0.0048)
    assert a["contact_count"].sum() > 0 and np.abs(a["angular_velocity"]).max() > 0
    wall, _, w = polydata(out / "vtk" / "wall.vtp")
    np.testing.assert_allclose(np.hypot(wall[:, 0], wall[:, 1]), 0.0048, rtol=1e-12)
    assert w.GetNumberOfPolys() == 48 and set(wall[:, 2]) == {0.0, 0.05}
    tex, ta, _ = polydata(out / "vtk" / "texture.vtp")
    ref = read_csv(out / "texture.csv")
    np.testing.assert_array_equal(tex, ref[["x", "y", "z"]].to_numpy())
    np.testing.assert_array_equal(ta["radius"], ref.radius)
    check_with_paraview(out / "vtk" / "grains.pvd", tmp_path, times, n)


def pipeflow_name(t):
    return f"grains_t{t:014.9f}.vtp"


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL], ids=["ctrl-c", "kill"])
def test_campaign_snapshots_survive_a_stop_and_resume(tmp_path, sig):
    """Ctrl-C checkpoints at the step it stops; SIGKILL leaves snapshots written after the last
    checkpoint, which the resumed run writes again."""
    base = long_scene()
    base["output"] = {"vtk_every": 10000}
    spec = write_json(tmp_path / "spec.json", {"name": "vtk", "base": base, "grid": {"initial.seed": [4]}})
    db = tmp_path / "a.sqlite"
    vtk_dir = tmp_path / "a.vtk"
    p = subprocess.Popen([BIN, "run", str(spec), "--db", str(db), "--threads", "1", "--checkpoint-every", "0.2"],
                         stderr=subprocess.PIPE, text=True)
    code, err = interrupt(p, lambda: len(list(vtk_dir.glob("*/grains_t*.vtp"))) >= 10, sig=sig)
    assert code == (130 if sig == signal.SIGINT else -signal.SIGKILL), err
    (run_dir,) = vtk_dir.iterdir()
    before = collection(run_dir / "grains.pvd")
    assert 10 <= len(before) < 51
    assert db.is_file() and run_dir.parent.parent == db.parent  # beside the results file, never inside
    cli("resume", "--db", db, "--threads", "1")
    entries = collection(run_dir / "grains.pvd")
    times = [t for t, _ in entries]
    np.testing.assert_allclose(times, [k * 10000 * 1e-6 for k in range(51)], rtol=1e-12, atol=1e-15)
    assert len(set(times)) == len(times) == 51
    # An uninterrupted run: the same snapshots, bit for bit, and the same results.
    cli("run", spec, "--db", tmp_path / "b.sqlite", "--threads", "1")
    ref = collection(tmp_path / "b.vtk" / run_dir.name / "grains.pvd")
    assert [t for t, _ in ref] == times
    for (_, fa), (_, fb) in zip(entries, ref):
        xa, aa, _ = polydata(fa)
        xb, ab, _ = polydata(fb)
        np.testing.assert_array_equal(xa, xb)
        for k in FIELDS:
            np.testing.assert_array_equal(aa[k], ab[k], err_msg=k)
    # Without snapshots (another run id): the same series, to the bit.
    plain = json.loads(spec.read_text())
    del plain["base"]["output"]
    cli("run", write_json(tmp_path / "plain.json", plain), "--db", tmp_path / "c.sqlite", "--threads", "1")
    a, c = pipeflow.Results(db), pipeflow.Results(tmp_path / "c.sqlite")
    (ida,), (idc,) = a.runs().run_id, c.runs().run_id
    assert ida == run_dir.name and ida != idc
    for k, v in a.series(ida).items():
        np.testing.assert_array_equal(v, c.series(idc)[k], err_msg=k)
    check_with_paraview(run_dir / "grains.pvd", tmp_path, times, len(xa))
