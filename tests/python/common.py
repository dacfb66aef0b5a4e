"""What the Python tests share: the CLI, small scenes and specs, CSV and JSON readers."""
import json
import os
import signal
import subprocess
import sys
import time

import pandas as pd

BIN = os.environ["PIPEFLOW_BIN"]

# About 100 grains on a 5 cm helix pipe: a tenth of a second of flow in well under a second.
SCENE = {
    "species": [{"diameter": 0.0024}],
    "volume_fraction": 0.2,
    "pipe": {"length": 0.05, "aspect_ratio": 4, "texture": {"kind": "helix", "pitch": 0.05}},
    "time": {"dt": "auto", "duration": 0.1, "transient": 0.02, "sample_interval": 0.002},
}


def long_scene(**time):
    """About 600 grains, 5e5 steps of 1e-6 s: seconds of stepping, long enough to interrupt."""
    settings = {"dt": 1e-6, "duration": 0.5, "transient": 0.1, "sample_interval": 0.002}
    settings.update(time)
    s = scene(**settings)
    s["pipe"] = {"length": 0.2, "aspect_ratio": 5, "texture": {"kind": "helix", "pitch": 0.05}}
    return s


def scene(**time):
    """SCENE with other time settings, e.g. scene(duration=1.0)."""
    s = json.loads(json.dumps(SCENE))
    s["time"].update(time)
    return s


def cli(*args, check=True):
    p = subprocess.run([BIN, *map(str, args)], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"pipeflow {' '.join(map(str, args))}: exit {p.returncode}\n{p.stderr}")
    return p


def write_json(path, doc):
    path.write_text(json.dumps(doc))
    return path


def read_csv(path):
    """A CSV as the files hold it: doubles parsed to the bit (they are written with 17 digits)."""
    return pd.read_csv(path, float_precision="round_trip")


def error_lines(stderr):
    """The CLI's 'error: PATH = VALUE: reason' lines without the prefix."""
    return [line[len("error: "):] for line in stderr.splitlines() if line.startswith("error: ")]


def wait_for(predicate, timeout, what):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what}")


def interrupt(process, ready, timeout=120, sig=signal.SIGINT):
    """Sends `sig` (Ctrl-C: SIGINT) to `process` once ready() holds; returns (exit code, stderr)."""
    try:
        wait_for(lambda: ready() or process.poll() is not None, timeout, "the run to get under way")
        assert process.poll() is None, "the run ended before it could be interrupted: make it longer"
        process.send_signal(sig)
        _, err = process.communicate(timeout=timeout)
    finally:
        if process.poll() is None:
            process.kill()
    return process.returncode, err


def python_env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in sys.path if p)
    return env
