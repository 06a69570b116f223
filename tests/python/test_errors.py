"""Bad input raises dynsim.Error with the file, the 1-based line and the status code the C
library reports (the same `file:line: expected X, found Y` the CLI prints), and leaves no
output behind; errors raised by Python callbacks come back as themselves."""
import os
import shutil

import numpy as np
import pytest

import dynsim
from dynsim import Status

JNT, MSL = "models/kick/kick.jnt", "data/kick_nominal.msl"


def copy_with_line(src, dst, lineno, text):
    lines = open(src).read().split("\n")
    lines[lineno - 1] = text
    open(dst, "w").write("\n".join(lines))


def test_missing_file():
    with pytest.raises(dynsim.Error) as e:
        dynsim.Model("no/such.jnt")
    assert e.value.code == Status.DYN_ERR_IO and e.value.file == "no/such.jnt"
    assert e.value.line == 0 and str(e.value).startswith("no/such.jnt: ")


def test_bad_number_in_joint_file_names_its_line(tmp_path):
    bad = str(tmp_path / "bad.jnt")
    copy_with_line(JNT, bad, 34, "mass heavy")     # line 34 is "mass 0.0" of the patella
    with pytest.raises(dynsim.Error) as e:
        dynsim.Model(bad, MSL)
    err = e.value
    assert (err.file, err.line) == (bad, 34)
    assert err.code in (Status.DYN_ERR_PARSE, Status.DYN_ERR_VALUE)
    assert "heavy" in err.message and str(err) == "%s:34: %s" % (bad, err.message)


def test_bad_params_line_and_no_output(tmp_path):
    for f in ("params_inverse.txt", "inverse.ktx"):
        shutil.copy(os.path.join("data", f), tmp_path / f)
    params = str(tmp_path / "params_inverse.txt")
    text = open(params).read().replace("../models/", os.path.abspath("models") + "/")
    lines = text.split("\n")
    n = next(i for i, l in enumerate(lines) if l.startswith("step_size")) + 1
    lines[n - 1] = "step_size fast"
    open(params, "w").write("\n".join(lines))
    out = tmp_path / "out"
    out.mkdir()
    with pytest.raises(dynsim.Error) as e:
        dynsim.run_params(params, output_dir=str(out))
    assert (e.value.file, e.value.line) == (params, n) and "fast" in e.value.message
    assert os.listdir(out) == []


def test_bad_motion_row(tmp_path):
    src = "data/kick.mot"
    lines = open(src).read().split("\n")
    n = next(i for i, l in enumerate(lines) if l.strip() == "endheader") + 5  # 2nd data row
    lines[n - 1] = lines[n - 1].replace(lines[n - 1].split()[1], "x1", 1)
    bad = str(tmp_path / "bad.mot")
    open(bad, "w").write("\n".join(lines))
    with pytest.raises(dynsim.Error) as e:
        dynsim.read_mot(bad)
    assert (e.value.file, e.value.line) == (bad, n) and e.value.code != Status.DYN_OK


def test_optimizer_unknown_muscle():
    with pytest.raises(dynsim.Error) as e:
        dynsim.Evaluator("data/params_forward.txt", "data/kick.mot", muscles=["no_such"])
    assert "no_such" in e.value.message and e.value.code != Status.DYN_OK
    with pytest.raises(TypeError):
        dynsim.Evaluator("data/params_forward.txt", "data/kick.mot", no_such_option=1)


def test_evaluator_bad_x():
    with dynsim.Evaluator("data/params_forward.txt", "data/kick.mot") as ev:
        with pytest.raises(dynsim.Error) as e:
            ev(np.zeros(ev.nx + 1))
        assert e.value.code == Status.DYN_ERR_BAD_ARG


def test_shapes_and_closed_handles():
    m = dynsim.Model(JNT, MSL)
    with pytest.raises(ValueError):
        m.geometry([0.0])
    with pytest.raises(ValueError):
        m.inverse_dynamics([0, 1], np.zeros((2, 2)), np.zeros((2, 2)), np.zeros((3, 2)))
    s = dynsim.Sim(m)
    m.close()                     # closes its sims first
    with pytest.raises(ValueError):
        s.step(0.01)
    with pytest.raises(ValueError):
        m.geometry([0.0, 0.0])


def test_callback_exception_comes_back():
    class Boom(Exception):
        pass

    def excite(t):
        if t > 0.05:
            raise Boom("at %g" % t)
        return np.zeros(7)
    with dynsim.Model(JNT, MSL) as m, dynsim.Sim(m, excitations=excite) as s:
        with pytest.raises(Boom):
            s.run(0.2, 0.01)
        assert s.t < 0.2
    with dynsim.Model(JNT, MSL) as m:
        with pytest.raises(ValueError):   # wrong length: 3 values for 7 muscles
            dynsim.Sim(m, excitations=lambda t: [0, 0, 0]).run(0.02, 0.01)


def test_optimizer_progress_can_stop_the_run():
    seen = []

    def progress(p):
        seen.append(p)
        return p["evaluations"] > 0        # stop at the first report after any evaluation
    with dynsim.Evaluator("data/params_forward.txt", "data/kick.mot", max_evals=200, stages=1,
                          threads=1, progress=progress) as ev:
        with pytest.raises(dynsim.Error) as e:
            ev.run()
    assert e.value.code == Status.DYN_ERR_CALLBACK
    assert seen and {"phase", "evaluations", "best_objective"} <= set(seen[0])
    assert seen[-1]["evaluations"] < 200
