"""pipeflow from Python: run a scene, run a campaign, read a results file (docs/python.md).

A thin layer over the libraries the `pipeflow` command uses (the C++ extension _pipeflow):
    simulate(scene, set=None, threads=1) -> dict    one run, as `pipeflow simulate`
    run(spec, db=None, threads=1) -> dict           a campaign, as `pipeflow run` (Ctrl-C: checkpoint, stop)
    Results(path)                                   a results file, read-only
Bad scenes and specs raise InputError, whose lines are the CLI's "PATH = VALUE: reason".
"""
import json
import os

import numpy as np
import pandas as pd

from . import _pipeflow

__version__ = _pipeflow.version
InputError = _pipeflow.InputError


def _document(x, what):
    """(text or path, is_path) for a dict, a JSON path or an os.PathLike."""
    if isinstance(x, dict):
        return json.dumps(x), False
    if isinstance(x, (str, os.PathLike)):
        return os.fspath(x), True
    raise TypeError(f"{what} must be a dict or a path to a JSON file, not {type(x).__name__}")


def _assignments(set):
    """--set KEY=VALUE strings from a dict {key: value} (values as JSON) or a list of strings."""
    if set is None:
        return []
    if isinstance(set, dict):
        return [f"{k}={json.dumps(v)}" for k, v in set.items()]
    return [str(a) for a in set]


def simulate(scene, set=None, threads=1):
    """Runs one scene (a dict, or the path of a scene file) to its end.

    `set`: overrides as `--set` takes them ({"time.duration": 0.1} or ["time.duration=0.1"]).
    Returns {"summary": the --json summary, "scene": the defaulted scene, "results": the scalar
    results a campaign would store, "series": {name: array} with "time" [s], "maps": {name:
    {"data": rows x cols, "time": [s], "z": [m] or "rho2": [m^2], ...}}}. The GIL is released
    while the engine steps; Ctrl-C stops the run and raises KeyboardInterrupt.
    """
    text, is_path = _document(scene, "scene")
    return _pipeflow.simulate(text, is_path, _assignments(set), int(threads))


def run(spec, db=None, threads=1, checkpoint_every=60.0, max_runs=None):
    """Registers a campaign (a spec dict or the path of a spec file) and runs every run not yet done.

    `db`: the results file (default results/<name>.sqlite); `threads`: engines at once (0: all
    cores). Ctrl-C checkpoints the running runs and stops them, then raises KeyboardInterrupt;
    calling run() again with the same spec and db continues from the checkpoints (as `pipeflow
    resume`). Returns this session's counts: done, failed, interrupted, skipped, unsaved.
    """
    text, is_path = _document(spec, "spec")
    return _pipeflow.run(text, is_path, "" if db is None else os.fspath(db), int(threads), float(checkpoint_every),
                         -1 if max_runs is None else int(max_runs))


def _frame(table):
    columns, rows = table
    return pd.DataFrame(rows, columns=columns)


class Results:
    """A results file opened read-only (works while a campaign writes it)."""

    def __init__(self, path):
        self.path = os.fspath(path)
        self._reader = _pipeflow.Reader(self.path)

    def campaigns(self):
        return self._reader.campaigns()

    def _campaign(self, campaign):
        return self._reader.resolve_campaign("" if campaign is None else str(campaign))

    def runs(self, campaign=None):
        """One row per run: run_id, the grid values, state, the scalar results (the table of `pipeflow query`)."""
        return _frame(self._reader.run_table(self._campaign(campaign)))

    def points(self):
        """The point_results view: each result's mean, standard error and seed count per grid point."""
        return _frame(self._reader.point_results())

    def query(self, sql):
        """Any read-only SQL statement (docs/schema.md) as a DataFrame."""
        return _frame(self._reader.query(sql))

    def _done(self, run_id):
        state = self._reader.run_state(run_id)
        if state is None:
            raise InputError(f"run_id = {run_id}: no such run in {self.path}")
        if state != "done":
            raise InputError(f"run_id = {run_id}: run is {state}, not done")

    def series(self, run_id):
        """{name: float64 array} of a done run: "time" [s], the columns of timeseries.csv, the onset counts."""
        self._done(run_id)
        return self._reader.series(run_id)

    def maps(self, run_id):
        """{name: {"data": float32 rows x cols, "time": [s], "z" [m] (density_s<k>) or "rho2" [m^2] (radial_s<k>)}}."""
        self._done(run_id)
        return self._reader.maps(run_id)


__all__ = ["simulate", "run", "Results", "InputError", "__version__"]
