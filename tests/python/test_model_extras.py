"""Model.energy, mass_centers, is_planar, muscle_wraps, excitation and run_params
warnings/strict against the C API (c_reference.c prints the same calls at the same inputs:
bit-identical, assert ==) plus one physics or closed-form check each from an independent
relation, its tolerance stated beside it."""
import os
import subprocess

import numpy as np
import pytest

import dynsim

JNT, MSL = "models/kick/kick.jnt", "data/kick_nominal.msl"
WJNT, WMSL = "tests/model/fixtures/wraplimb.jnt", "tests/model/fixtures/wraplimb.msl"


@pytest.fixture
def kick():
    with dynsim.Model(JNT, MSL) as m:
        yield m


def test_energy_equals_c(kick, ref):
    e = kick.energy(ref["geometry_q"], ref["extras_u"])
    assert [e[k] for k in ("kinetic", "gravity", "restraint", "total")] == ref["energy"]


def test_kinetic_energy_is_half_u_m_u(kick, ref):
    # Second route: the mass matrix column by column from inverse dynamics with gravity,
    # restraints and muscles off at zero speed (tau = M qdd exactly, no velocity terms).
    q, u = np.array(ref["geometry_q"]), np.array(ref["extras_u"])
    n = kick.nq
    M = kick.inverse_dynamics(np.zeros(n), np.tile(q, (n, 1)), np.zeros((n, n)), np.eye(n),
                              gravity=False, restraints=False).T
    ke = 0.5 * u @ M @ u
    # two floating-point routes through the same inertias: rounding only (1e-12 relative)
    assert kick.energy(q, u)["kinetic"] == pytest.approx(ke, rel=1e-12)
    # gravity potential -m_total g . c_total from the whole-body mass centre (last row)
    mtot = sum(s.mass for s in kick.segments)
    g = np.zeros(3)
    kick._lib.dyn_model_get_gravity(kick.handle, dynsim._core._dp(g))
    c = kick.mass_centers(q)[-1]
    assert kick.energy(q, u)["gravity"] == pytest.approx(-mtot * g @ c, rel=1e-12, abs=1e-12)


def test_mass_centers_equal_c(kick, ref):
    pos, vel = kick.mass_centers(ref["geometry_q"], ref["extras_u"])
    assert pos.ravel().tolist() == ref["mass_center_pos"]
    assert vel.ravel().tolist() == ref["mass_center_vel"]
    assert pos.shape == (len(kick.segments) + 1, 3)
    # without u only the positions, the same numbers
    assert kick.mass_centers(ref["geometry_q"]).ravel().tolist() == ref["mass_center_pos"]


def test_mass_center_velocity_is_the_derivative_of_position(kick, ref):
    q, u = np.array(ref["geometry_q"]), np.array(ref["extras_u"])
    _, vel = kick.mass_centers(q, u)
    h = 1e-5
    fd = (kick.mass_centers(q + h * u) - kick.mass_centers(q - h * u)) / (2 * h)
    # central difference: truncation O(h^2 |u|^3 L) ~ 1e-9 m/s for a 1 m leg, rounding
    # ~1e-16 / 1e-5 = 1e-11; 1e-7 leaves margin
    np.testing.assert_allclose(vel, fd, rtol=0, atol=1e-7)


def test_is_planar_equals_c_and_planar_motion_has_no_z(kick, ref):
    assert kick.is_planar == bool(ref["is_planar"])
    with dynsim.Model(WJNT, WMSL) as w:
        assert w.is_planar == bool(ref["wrap_is_planar"])
    if kick.is_planar:
        # a planar model's mass centres move in x-y only: z velocity zero at any state
        rng = np.random.default_rng(3)
        for _ in range(5):
            q = rng.uniform(-1, 1, kick.nq)
            _, vel = kick.mass_centers(q, rng.uniform(-5, 5, kick.nq))
            # exact zeros up to rounding in the segment rotations (1e-12 m/s)
            assert np.max(np.abs(vel[:, 2])) < 1e-12


def test_muscle_wraps_equal_c(ref):
    with dynsim.Model(WJNT, WMSL) as w:
        q = ref["wrap_q"]
        assert len(q) == w.nq
        nwrapping = 0
        for mus in w.muscle_names:
            names, wrapping, tangent = w.muscle_wraps(q, mus)
            assert names == ref["wrap_%s_names" % mus]
            assert wrapping.astype(int).tolist() == ref["wrap_%s_wrapping" % mus]
            t = tangent.ravel()
            r = np.array(ref["wrap_%s_tangent" % mus], dtype=float)
            assert np.array_equal(np.isnan(t), np.isnan(r))
            assert t[~np.isnan(t)].tolist() == r[~np.isnan(r)].tolist()
            # the contract: tangent points NaN exactly where the object does not wrap
            for k in range(len(names)):
                assert np.all(np.isnan(tangent[k])) == (not wrapping[k])
            nwrapping += int(wrapping.sum())
        assert nwrapping > 0  # the fixture wraps at its default pose, else the test is empty


def test_wrapping_path_is_longer_than_its_tangent_chord(ref):
    # arc >= chord: where an object wraps, the muscle-tendon length is at least the straight
    # distance between its two tangent points (both lie on the path)
    with dynsim.Model(WJNT, WMSL) as w:
        q = ref["wrap_q"]
        lmt, _ = w.geometry(q)
        for im, mus in enumerate(w.muscle_names):
            _, wrapping, tangent = w.muscle_wraps(q, im)
            for k in np.flatnonzero(wrapping):
                assert lmt[im] >= np.linalg.norm(tangent[k, 1] - tangent[k, 0])


def test_muscle_wraps_errors():
    with dynsim.Model(WJNT, WMSL) as w:
        with pytest.raises(KeyError):
            w.muscle_wraps(np.zeros(w.nq), "no_such_muscle")
        with pytest.raises(ValueError):
            w.muscle_wraps(np.zeros(w.nq + 1), 0)
        with pytest.raises(dynsim.Error) as e:  # the C API's bad-argument report
            w.muscle_wraps(np.zeros(w.nq), w.nmuscle)
        assert "muscle index" in str(e.value)
        with pytest.raises(ValueError):
            w.energy(np.zeros(w.nq), np.zeros(w.nq + 1))


def _warning_params(tmp_path):
    # params_inverse.txt with absolute inputs, outputs in tmp_path, and one flag dynsim
    # ignores with a warning ("output_spring_forces yes", src/io/params.c)
    root = os.getcwd()
    lines = []
    for ln in open("data/params_inverse.txt"):
        k = ln.split()
        if k and k[0] == "joint_file":
            ln = "joint_file %s/models/kick/kick.jnt\n" % root
        elif k and k[0] == "kinetics_file":
            ln = "kinetics_file %s/data/inverse.ktx\n" % root
        elif k and k[0] in ("output_motion_file", "output_kinetics_file"):
            ln = "%s %s/%s\n" % (k[0], tmp_path, k[1])
        lines.append(ln)
    lines.append("output_spring_forces yes\n")
    p = tmp_path / "p.txt"
    p.write_text("".join(lines))
    return p, len(lines)


def test_run_warnings_and_strict(tmp_path, cli):
    p, nline = _warning_params(tmp_path)
    r = dynsim.run_params(str(p))
    assert r.warnings == ["%s:%d: \"output_spring_forces yes\" is not supported by dynsim and "
                          "is ignored" % (p, nline)]
    # the CLI prints the same line (prefixed "dynsim: warning: ") on stderr
    cl = subprocess.run([cli, "run", str(p)], capture_output=True, text=True)
    assert cl.returncode == 0 and ("dynsim: warning: " + r.warnings[0]) in cl.stderr
    for f in tmp_path.glob("*.mot"):
        f.unlink()
    with pytest.raises(dynsim.Error) as e:
        dynsim.run_params(str(p), strict=True)
    assert e.value.line == nline and e.value.code == dynsim.Status.DYN_ERR_VALUE
    assert not list(tmp_path.glob("*.mot"))  # strict: nothing written
    # no warnings on the bundled file
    assert dynsim.run_params("data/params_inverse.txt", output_dir=str(tmp_path)).warnings == []


XJNT, XMSL = "tests/unit/fixtures/bad_models/two_link.jnt", "tests/unit/fixtures/excitation.msl"


def test_excitation_equals_c_and_interpolates_its_knots(ref):
    with dynsim.Model(XJNT, XMSL) as m:
        xs = -0.05 + 0.05 * np.arange(12)  # the same expression c_reference evaluates
        seen = 0
        for mus in m.muscle_names:
            e = m.excitation(mus)
            key = "excitation_" + mus
            assert (e is None) == (key not in ref)
            if e is None:
                continue
            seen += 1
            assert e(xs).tolist() == ref[key]
            assert e(float(xs[3])) == ref[key][3]
            if e.kind == "linear":
                # a linear function through its knots: the knots exactly (up to 1 ulp of the
                # Taylor form), and each midpoint the mean of its neighbours (rounding, 1e-14)
                np.testing.assert_allclose(e(e.x), e.y, rtol=0, atol=1e-14)
                mid = 0.5 * (e.x[:-1] + e.x[1:])
                np.testing.assert_allclose(e(mid), 0.5 * (e.y[:-1] + e.y[1:]), rtol=0, atol=1e-14)
        assert seen >= 4  # the fixture's step, linear, spline and gencoord functions
        # the file's own knots (tests/unit/fixtures/excitation.msl, m_linear)
        lin = m.excitation("m_linear")
        assert lin.kind == "linear" and not lin.gencoord
        assert lin.x.tolist() == [0.0, 0.2, 0.4] and lin.y.tolist() == [0.0, 1.0, 0.5]
        assert m.excitation("m_gencoord").gencoord
        assert m.excitation("m_step").kind == "step"


def test_energy_is_conserved_along_a_passive_sim():
    # kick without muscles: gravity and joint restraints only, both conservative, so
    # kinetic + gravity + restraint potential stays at its start value. Measured drift over
    # 0.5 s: 7.5e-2 J at accuracy 1e-4, 1.6e-3 J at 1e-6, 2.5e-5 J at 1e-8 (it falls with the
    # tolerance, as integration error does); 1e-3 J at 1e-8 is 40x that, 5e-5 of the peak
    # kinetic energy (~20 J).
    with dynsim.Model(JNT) as m:
        s = dynsim.Sim(m, q0=[-0.4, 1.7], accuracy=1e-8)
        e0 = m.energy(s.q, s.u)
        assert e0["kinetic"] == 0  # starts at rest
        drift, peak = 0.0, 0.0
        for _ in range(50):
            s.step(0.01)
            e = m.energy(s.q, s.u)
            drift, peak = max(drift, abs(e["total"] - e0["total"])), max(peak, e["kinetic"])
        assert peak > 5  # the leg really swings (else the check is empty)
        assert drift < 1e-3
