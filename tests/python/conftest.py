"""Shared fixtures of the pytest suite of the Python module hexflow (run by ctest, which sets
PYTHONPATH to build/python, HEXFLOW_EXE to the CLI and HEXFLOW_DATA to data/)."""

import json
import os
import subprocess
from pathlib import Path

import pytest

DATA = Path(os.environ.get("HEXFLOW_DATA", Path(__file__).resolve().parents[2] / "data"))
EXE = os.environ.get("HEXFLOW_EXE", str(Path(__file__).resolve().parents[2] / "build/drivers/hexflow"))


@pytest.fixture
def data():
    return DATA


def run_cli(*args, check=True):
    """Runs the hexflow CLI; returns the CompletedProcess (text)."""
    p = subprocess.run([EXE, *map(str, args)], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError("hexflow {} exited {}: {}".format(" ".join(map(str, args)),
                                                             p.returncode, p.stderr))
    return p


def cli_json(*args):
    return json.loads(run_cli(*args).stdout)
