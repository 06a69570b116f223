"""examples/kick_lab.py runs the lab end to end (small optimizer budget): its inverse and
forward runs write the C runs' files byte for byte, and the four plots are written."""
import filecmp
import os
import subprocess
import sys

import pytest

from conftest import ROOT


def test_kick_lab_example(ref, tmp_path):
    pytest.importorskip("matplotlib")
    pytest.importorskip("pandas")
    out = tmp_path / "lab"
    p = subprocess.run([sys.executable, "examples/kick_lab.py", "--out", str(out),
                        "--max-evals", "40", "--threads", "2"], cwd=ROOT, capture_output=True,
                       text=True)
    assert p.returncode == 0, p.stderr
    for f in ("inverse.mot", "inverse_out.ktx", "forward.mot", "forward_out.ktx"):
        assert filecmp.cmp(out / f, os.path.join(ref["outdir"], f), shallow=False), f
    for f in ("inverse_torques", "forward_vs_nominal", "hip_reactions", "optimized_vs_nominal"):
        assert (out / (f + ".png")).stat().st_size > 10000, f
    # the printed peak is the C run's (c_reference), as the example formats it
    cols = ref["inverse_columns"]
    tau = ref["inverse"][:, cols.index("hip_flexion_torque")]
    k = abs(tau).argmax()
    assert "peak hip_flexion torque %.1f N m at t = %.2f s" % (tau[k], ref["inverse"][k, 0]) \
        in p.stdout
