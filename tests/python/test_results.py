"""Python results against the C API's (c_reference) and the CLI's.

Where Python and C call the same library function with the same inputs, the numbers must be
bit-identical (assert ==): any difference is a marshalling bug (wrong shape, order, copy or
conversion). Physics checks use an independent relation, with the tolerance stated."""
import filecmp
import math
import os
import subprocess
import threading

import numpy as np
import pytest

import dynsim

JNT, MSL = "models/kick/kick.jnt", "data/kick_nominal.msl"


def table_array(t):
    return np.column_stack([np.asarray(t[k]) for k in t.keys()])


@pytest.mark.parametrize("run", ["inverse", "forward"])
def test_run_params_equals_c_and_writes_the_cli_files(run, ref, cli, tmp_path):
    py_dir, cli_dir = tmp_path / "py", tmp_path / "cli"
    py_dir.mkdir()
    cli_dir.mkdir()
    r = dynsim.run_params("data/params_%s.txt" % run, output_dir=str(py_dir))
    assert r.inverse == (run == "inverse")
    assert list(r.motion.keys()) == ref[run + "_columns"]
    # same call as c_reference's dyn_run_params: bit-identical
    assert np.array_equal(table_array(r.motion), ref[run])
    subprocess.run([cli, "run", "data/params_%s.txt" % run, "--out-dir", str(cli_dir),
                    "--quiet"], check=True)
    names = sorted(os.listdir(cli_dir))
    assert names == sorted(os.listdir(py_dir)) and len(names) == 2
    for n in names:  # the files the CLI writes, byte for byte
        assert filecmp.cmp(py_dir / n, cli_dir / n, shallow=False), n
    assert os.path.samefile(r.output_motion, py_dir / names[names[0].endswith(".ktx")])


def test_geometry_equals_c(ref):
    with dynsim.Model(JNT, MSL) as m:
        lmt, r = m.geometry(ref["geometry_q"])
        assert lmt.tolist() == ref["geometry_lmt"]
        assert r.reshape(-1).tolist() == ref["geometry_r"]
        # moment arm r = -dL/dq against a central difference of the lengths: step h = 1e-6
        # rad gives truncation ~h^2 L''' ~ 1e-13 m and round-off ~1e-16/h = 1e-10 m, so 1e-8 m
        h, q = 1e-6, np.array(ref["geometry_q"])
        for j in range(m.nq):
            dq = np.zeros(m.nq)
            dq[j] = h
            fd = -(m.geometry(q + dq)[0] - m.geometry(q - dq)[0]) / (2 * h)
            assert np.allclose(fd, r[:, j], rtol=0, atol=1e-8)


def run_q(ref):
    """q, q', q'' (rad) of the inverse run's output (deg), converted as c_reference does."""
    cols, d = ref["inverse_columns"], ref["inverse"]
    names = ["hip_flexion", "knee_flexion"]
    get = [[d[:, cols.index(n + s)] * math.pi / 180 for n in names] for s in ("", "_vel", "_acc")]
    return d[:, 0], *[np.column_stack(g) for g in get]


def test_inverse_dynamics_equals_c_and_the_run(ref):
    t, q, qd, qdd = run_q(ref)
    with dynsim.Model(JNT, MSL) as m:
        tau = m.inverse_dynamics(t, q, qd, qdd)
    assert tau.reshape(-1).tolist() == ref["arrays_tau"]
    # second path: the run's own torques (spline derivatives in rad, not the deg output) agree
    # to round-off of the deg -> rad conversion: 1e-12 of the peak torque
    cols = ref["inverse_columns"]
    run_tau = ref["inverse"][:, [cols.index("hip_flexion_torque"),
                                 cols.index("knee_flexion_torque")]]
    assert np.abs(tau - run_tau).max() <= 1e-12 * np.abs(run_tau).max()


def test_reactions_decompose_by_newton(ref):
    t, q, qd, qdd = run_q(ref)
    with dynsim.Model(JNT, None) as m:
        r = m.reactions("hip", t, q, qd, qdd)
        g = np.zeros(3)
        dynsim._lib.lib().dyn_model_get_gravity(m.handle, dynsim._core._dp(g))
        distal = sum(s.mass for s in m.segments if s.name not in ("ground", "pelvis"))
    # no muscles, no external loads: contact = inertial + gravity (round-off, 1e-9 N), and the
    # gravity part is minus the weight of the leg distal to the hip, -sum(m) g
    assert np.allclose(r["contact_force"], r["inertial_part"] + r["gravity_part"], atol=1e-9)
    assert np.abs(r["muscle_part"]).max() < 1e-9
    assert np.allclose(r["gravity_part"][:, :2], -distal * g[:2], rtol=1e-12, atol=1e-9)
    # the run's columns hip_reaction_x/y are the same load, from the run's own rad splines (our
    # q went through deg and back): round-off, 1e-12 of the peak load
    cols = ref["inverse_columns"]
    for k, ax in enumerate("xy"):
        col = ref["inverse"][:, cols.index("hip_reaction_" + ax)]
        assert np.abs(r["contact_force"][:, k] - col).max() <= 1e-12 * np.abs(col).max()


def test_sim_equals_c_readme_example(ref):
    with dynsim.Model(JNT, MSL) as m:
        s = dynsim.Sim(m, q0=ref["sim_q0"])
        qs = []
        for _ in range(40):
            s.step(0.01)
            qs.append(s.q)
        assert np.array(qs).reshape(-1).tolist() == ref["sim_q"]
        s2 = dynsim.Sim(m, q0=ref["sim_q0"])
        tab = s2.run(0.4, 0.01)
        t = np.asarray(tab["time"])
        assert len(t) == 41 and abs(t[-1] - 0.4) < 1e-9
        assert np.column_stack([tab["hip_flexion"], tab["knee_flexion"]])[1:].reshape(-1) \
            .tolist() == ref["sim_q"]


def test_sim_pulses_equal_callable_and_muscle_file():
    # the muscle file's own pulses, given as a dict, as a callable, or left to the library:
    # the same excitations (model 8 rule e = level on [onset, offset)), so the same motion to
    # the integrator's error. Left to the library, the activations are taken in closed form
    # (docs/model.md#exact-activation); through a callback they are integrated. At accuracy
    # 1e-6 the two differed by 2e-5 rad, so all run at 1e-9 (atol 1e-6 rad).
    with dynsim.Model(JNT, "data/kick_guess.msl") as m:
        pulses = {mu.name: mu.pulse for mu in m.muscles if mu.pulse}
        assert pulses, "kick_guess.msl has pulses"
        q0 = [-10 * math.pi / 180, 70 * math.pi / 180]
        a = dynsim.Sim(m, q0=q0, excitations=pulses, accuracy=1e-9).run(0.3, 0.01)
        b = dynsim.Sim(m, q0=q0, excitations=dynsim.pulses_to_excitation(m, pulses),
                       accuracy=1e-9).run(0.3, 0.01)
        c = dynsim.Sim(m, q0=q0, accuracy=1e-9).run(0.3, 0.01)
        assert np.array_equal(table_array(a), table_array(b))
        assert np.allclose(table_array(a)[:, 1:3], table_array(c)[:, 1:3], atol=1e-6)
        knee = np.asarray(a["knee_flexion"])
        assert abs(knee[-1] - knee[0]) > 0.1  # it kicks


def test_evaluator_equals_c_and_is_thread_safe(ref):
    with dynsim.Evaluator("data/params_forward.txt", "data/kick.mot") as ev:
        assert ev.muscles == ["rect_fem", "glut_max2", "med_gas"]
        assert ev.x0.tolist() == ref["opt_x"]
        e = ev.evaluate(ev.x0)
        assert [e["objective"], e["rms_deg"], e["t_reached_s"]] == ref["opt_eval"]
        assert e["rms_coord_deg"].tolist() == ref["opt_rms_coord"]
        xs = [ev.x0 + 0.01 * k for k in range(4)]
        serial = [ev(x) for x in xs]
        par = [None] * 4

        def work(k):
            par[k] = ev(xs[k])
        th = [threading.Thread(target=work, args=(k,)) for k in range(4)]
        for t in th:
            t.start()
        for t in th:
            t.join()
        assert par == serial


def test_mot_and_ktx_round_trip(ref, tmp_path):
    inv = dynsim.read_mot(os.path.join(ref["outdir"], "inverse.mot"))
    assert list(inv.keys()) == ref["inverse_columns"]
    # the file holds %.10g-class values: 1e-9 relative of each value
    assert np.allclose(table_array(inv), ref["inverse"], rtol=1e-9, atol=1e-12)
    dynsim.write_mot(tmp_path / "again.mot", inv, name="sd_motion")
    assert filecmp.cmp(tmp_path / "again.mot", os.path.join(ref["outdir"], "inverse.mot"),
                       shallow=False)
    k = dynsim.read_ktx("data/inverse.ktx")
    assert table_array(k).shape == (100, 7) and list(k.keys())[1] == "hip_flexion_gcv_10"
    dynsim.write_ktx(tmp_path / "k.ktx", k, otherdata=4)
    assert np.array_equal(table_array(dynsim.read_ktx(tmp_path / "k.ktx")), table_array(k))


def test_optimize_mirrors_the_cli(tmp_path, cli):
    for d in ("py", "cli"):
        (tmp_path / d).mkdir()
    res = dynsim.optimize("data/params_forward.txt", "data/kick.mot",
                          out_msl=str(tmp_path / "py" / "optimized.msl"), max_evals=24,
                          stages=1, starts=1, threads=2, seed=3)
    subprocess.run([cli, "optimize", "data/params_forward.txt", "--target", "data/kick.mot",
                    "--max-evals", "24", "--stages", "1", "--starts", "1", "--threads", "2",
                    "--seed", "3", "-o", str(tmp_path / "cli" / "optimized.msl"), "--quiet"],
                   check=True)
    # the same search (deterministic for one seed), so the same muscle file and motion
    for f in ("optimized.msl", "optimized.mot"):
        assert filecmp.cmp(tmp_path / "py" / f, tmp_path / "cli" / f, shallow=False), f
    assert res["run"].output_motion == str(tmp_path / "py" / "optimized.mot")
    # the result's arrays come sized by the request (nx = 9, ncoord = 2), copied before the
    # C result is freed
    assert res["nx"] == 9 and res["x"].shape == (9,) and res["static_x"].shape == (9,)
    assert res["ncoord"] == 2 and res["rms_coord_deg"].shape == (2,)
    with dynsim.Evaluator("data/params_forward.txt", "data/kick.mot") as ev:
        e = ev.evaluate(res["x"], final=True)
        assert e["objective"] == res["best"]["objective"]
        assert e["rms_coord_deg"].tolist() == res["best"]["rms_coord_deg"].tolist()
        # the muscle file's pulses are point 0 of the global sample: the best is no worse
        assert res["best_search"]["objective"] <= ev(ev.x0)
