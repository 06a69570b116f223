"""The binding uses only the public API and finds the library in the documented order:
DYNSIM_LIB (file or directory), then pkg-config's libdir of dynsim.pc, then the build tree."""
import glob
import os
import re
import subprocess
import sys

import pytest

import dynsim._lib as L
from conftest import ROOT


def test_only_functions_declared_in_c_api_headers():
    text = "".join(open(h).read() for h in glob.glob(os.path.join(ROOT, "c_api", "*.h")))
    declared = set(re.findall(r"\b(dyn_\w+)\s*\(", text))
    assert set(L._PROTOS) <= declared, sorted(set(L._PROTOS) - declared)


def run_find(env):
    code = "import dynsim._lib as L; print(L.find_library())"
    base = {k: v for k, v in os.environ.items() if k != "DYNSIM_LIB"}
    base.update(env)
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=base, cwd=ROOT)


def test_lookup_order(tmp_path):
    real = os.path.abspath(L.find_library())
    libdir = os.path.dirname(real)
    # DYNSIM_LIB as the file and as its directory
    assert run_find({"DYNSIM_LIB": real}).stdout.strip() == real
    assert run_find({"DYNSIM_LIB": libdir}).stdout.strip() == os.path.join(libdir, "libdynsim.so")
    p = run_find({"DYNSIM_LIB": str(tmp_path)})          # set but empty: an error, no fallback
    assert p.returncode != 0 and "DYNSIM_LIB" in p.stderr
    # pkg-config comes next: a pkg-config that names a directory holding a libdynsim.so.0
    pcdir, fake = tmp_path / "pc", tmp_path / "bin"
    pcdir.mkdir()
    fake.mkdir()
    os.symlink(real, pcdir / "libdynsim.so.0")
    (fake / "pkg-config").write_text("#!/bin/sh\n[ \"$2\" = dynsim ] && echo %s\n" % pcdir)
    (fake / "pkg-config").chmod(0o755)
    path = "%s:%s" % (fake, os.environ["PATH"])
    assert run_find({"PATH": path}).stdout.strip() == str(pcdir / "libdynsim.so.0")


def test_loaded_library_version_matches_package():
    import dynsim
    assert dynsim.version() == dynsim.__version__
