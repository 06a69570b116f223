"""README.md "From Python": its two commands, run as written on a PATH whose python3, python and
pip are broken (as a pyenv shim could be) and with pip forbidden to use any index (no
network), then its ```python snippet with the venv's Python from the repository root. The
snippet must print the C example's line (tests/unit/readme_example_test.c's output) and
the error with file:line."""
import os
import re
import subprocess

import pytest

from conftest import ROOT, build_dir


def section(title):
    text = open(os.path.join(ROOT, "README.md")).read()
    body = text.split("\n## " + title + "\n", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"^```(\w*)\n(.*?)^```$", body, re.S | re.M)
    return blocks


def test_readme_python_section(tmp_path):
    pytest.importorskip("pandas")  # the snippet prints a DataFrame
    if subprocess.run(["/usr/bin/python3", "-c", "import ensurepip"]).returncode != 0:
        pytest.skip("python3-venv missing (bash scripts/deps.sh installs it)")
    blocks = section("From Python")
    commands = [b for lang, b in blocks if lang == ""][0].strip().split("\n")
    snippet = [b for lang, b in blocks if lang == "python"][0]
    assert len(commands) == 2 and all(c.startswith(("/usr/bin/python3", ".venv/")) for c in
                                      commands), commands
    fake = tmp_path / "fakebin"
    fake.mkdir()
    for name in ("python3", "python", "pip", "pip3"):
        (fake / name).write_text("#!/bin/sh\necho 'wrong %s on PATH' >&2\nexit 97\n" % name)
        (fake / name).chmod(0o755)
    work = tmp_path / "work"
    work.mkdir()
    os.symlink(os.path.join(ROOT, "python"), work / "python")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "DYNSIM_LIB")}
    env.update(PATH="%s:%s" % (fake, env.get("PATH", "/usr/bin:/bin")), PIP_NO_INDEX="1",
               PIP_NO_CACHE_DIR="1", PIP_DISABLE_PIP_VERSION_CHECK="1")
    for c in commands:
        p = subprocess.run(["bash", "-c", c], cwd=work, env=env, capture_output=True, text=True)
        assert p.returncode == 0, (c, p.stdout, p.stderr)
    # the snippet, from the repository root, with the venv's Python; the library is found
    # through the build tree the package was installed from (no DYNSIM_LIB, no PYTHONPATH)
    p = subprocess.run([str(work / ".venv" / "bin" / "python"), "-c", snippet], cwd=ROOT,
                       env=env, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    c_example = subprocess.run([os.path.join(build_dir(), "tests", "unit_readme_example_test")],
                               cwd=ROOT, capture_output=True, text=True)
    c_line = [l for l in c_example.stdout.splitlines() if l.startswith("hip ")][0]
    lines = p.stdout.splitlines()
    assert lines[0] == c_line
    assert "hip_flexion_torque" in lines[1]
    assert lines[-1].startswith("data/kick.mot:1: expected ")
