"""Shared fixtures: the C reference results (tests/python/c_reference.c, %.17g JSON) and the CLI."""
import json
import os
import subprocess

import numpy as np
import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def build_dir():
    return os.environ.get("DYN_BUILD_DIR", os.path.join(ROOT, "build"))


@pytest.fixture(scope="session")
def c_reference():
    exe = os.environ.get("DYN_C_REFERENCE", os.path.join(build_dir(), "tests", "c_reference"))
    return exe


@pytest.fixture(scope="session")
def ref(c_reference, tmp_path_factory):
    out = tmp_path_factory.mktemp("c_ref")
    p = subprocess.run([c_reference, "results", str(out)], cwd=ROOT, capture_output=True,
                       text=True, check=True)
    r = json.loads(p.stdout)
    r["outdir"] = str(out)
    for run in ("inverse", "forward"):
        cols = r[run + "_columns"]
        r[run] = np.array(r[run + "_data"]).reshape(-1, len(cols))
    return r


@pytest.fixture(scope="session")
def cli():
    return os.path.join(build_dir(), "bin", "dynsim")


@pytest.fixture(autouse=True)
def at_root(monkeypatch):
    monkeypatch.chdir(ROOT)
