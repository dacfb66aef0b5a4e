"""Runs one pytest file of tests/python under ctest: exit 77 (SKIP_RETURN_CODE) when a module the
file needs is missing, else pytest's exit code.

Usage: run.py TEST_FILE [MODULE ...]   (PIPEFLOW_BIN and PYTHONPATH set by tests/CMakeLists.txt)
"""
import importlib
import sys

for name in ["pytest", "numpy", "pandas"] + sys.argv[2:]:
    try:
        importlib.import_module(name)
    except ImportError as e:
        print(f"skipped: {name} is not importable ({e}); scripts/setup.sh installs it", file=sys.stderr)
        sys.exit(77)

import tempfile  # noqa: E402

import pytest  # noqa: E402

# A folder of its own: ctest -j runs several pytest sessions at once, and pytest prunes the
# numbered folders of its shared default.
with tempfile.TemporaryDirectory(prefix="pipeflow-pytest-") as base:
    sys.exit(pytest.main(["-q", "-p", "no:cacheprovider", "--basetemp", base, sys.argv[1]]))
