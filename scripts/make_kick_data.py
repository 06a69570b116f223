#!/usr/bin/env python3
"""make_kick_data.py -- regenerate data/kick.mot and data/inverse.ktx byte for byte.

Python 3 standard library only; needs a built dynsim (README command 1 or 2 builds it).

    python3 scripts/make_kick_data.py            # rewrite data/kick.mot, data/inverse.ktx
    python3 scripts/make_kick_data.py --check    # exit 1 if the files differ from a rebuild
    python3 scripts/make_kick_data.py OUTDIR     # write the two files into OUTDIR instead
    DYNSIM=path/to/dynsim python3 ...            # another binary (default build/bin/dynsim)

The nominal kick is a muscle-driven FORWARD SIMULATION of the kick model, so the model can
actually perform it (no public kick history exists, docs/leg-data.md#kick-kinematics; an earlier
minimum-jerk design asked for more hip-flexion moment than the model's muscles have):
data/params_nominal.txt starts from the wind-up posture (hip -10 deg, knee 70 deg, at rest)
and data/kick_nominal.msl excites only the three lab muscles with rectangular pulses
(rect_fem 0-0.30 s at 1.0, med_gas 0-0.70 s at 1.0, glut_max2 0.35-0.65 s at 0.5; CVODE,
tolerance 1e-8, reported every 0.01 s). kick.mot keeps time, hip_flexion and knee_flexion.

inverse.ktx = the kick at 100 Hz (t = 0.00 .. 0.99 s) plus Gaussian noise
(sigma = 0.2 deg, seed 2003, Box-Muller on random.Random(seed).random(); per frame the hip
sample is drawn first, then the knee), plus four deliberately unusable "_bogus" columns.
See data/README.md.
"""
import math
import os
import random
import shutil
import subprocess
import sys
import tempfile

SIGMA_DEG = 0.2
SEED = 2003
MOT_STEP_S = 0.01
MOT_ROWS = 101         # 0 .. 1 s
KTX_FRAMES = 100       # 0 .. 0.99 s at 100 Hz

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..")


def simulate():
    """Run data/params_nominal.txt with dynsim; return rows (t, hip, knee) in degrees."""
    dynsim = os.environ.get("DYNSIM", os.path.join(ROOT, "build", "bin", "dynsim"))
    tmp = tempfile.mkdtemp(prefix="kickdata")
    try:
        subprocess.run([dynsim, "run", os.path.join(ROOT, "data", "params_nominal.txt"),
                        "--out-dir", tmp, "--quiet"], check=True)
        with open(os.path.join(tmp, "kick_nominal_out.mot")) as f:
            lines = f.read().split("\n")
    finally:
        shutil.rmtree(tmp)
    i = lines.index("endheader") + 2
    names = lines[i].split()
    cols = [names.index(c) for c in ("time", "hip_flexion", "knee_flexion")]
    rows = []
    for line in lines[i + 1:]:
        v = line.split()
        if v:
            rows.append(tuple(float(v[c]) for c in cols))
    assert len(rows) == MOT_ROWS, "expected %d rows, got %d" % (MOT_ROWS, len(rows))
    return rows


def kick_mot(rows):
    """data/kick.mot: Pipeline motion header of spec 5.4, %12.7lf + TAB per value."""
    out = ["name sd_motion",
           "datacolumns 3",
           "datarows %d" % MOT_ROWS,
           "range %f %f" % (0.0, (MOT_ROWS - 1) * MOT_STEP_S),
           "cursor 1.0 1.0 0.0",
           "keys m_key",
           "wrap",
           "enforce_loops no",
           "enforce_constraints no",
           "calc_derivatives %f" % MOT_STEP_S,
           "endheader",
           "",
           "time\thip_flexion\tknee_flexion\t"]
    for r in rows:
        out.append("".join("%12.7f\t" % v for v in r))
    return "\n".join(out) + "\n"


def noise_pairs(n):
    """n pairs of independent N(0, SIGMA_DEG^2) samples (Box-Muller, fixed seed)."""
    rng = random.Random(SEED)
    pairs = []
    for _ in range(n):
        u1 = 1.0 - rng.random()          # (0, 1]: log is finite
        u2 = rng.random()
        rad = math.sqrt(-2.0 * math.log(u1))
        pairs.append((SIGMA_DEG * rad * math.cos(2.0 * math.pi * u2),
                      SIGMA_DEG * rad * math.sin(2.0 * math.pi * u2)))
    return pairs


def inverse_ktx(rows):
    """data/inverse.ktx: spec 6.1 kinetics layout, noisy angles + bogus columns."""
    n = KTX_FRAMES
    t = [i * 0.01 for i in range(n)]
    eps = noise_pairs(n)
    h = [rows[i][1] + eps[i][0] for i in range(n)]
    k = [rows[i][2] + eps[i][1] for i in range(n)]

    # bogus "velocity": forward difference in deg per FRAME (never divided by dt, so 100x too
    # small), last frame repeated; bogus "acceleration": second difference in deg per frame^2
    # (not divided by dt^2), end frames repeated -- dominated by the noise (sigma * sqrt(6)).
    def fd1(x):
        d = [x[i + 1] - x[i] for i in range(n - 1)]
        return d + [d[-1]]

    def fd2(x):
        d = [x[i + 1] - 2.0 * x[i] + x[i - 1] for i in range(1, n - 1)]
        return [d[0]] + d + [d[-1]]

    cols = [t, h, k, fd1(h), fd1(k), fd2(h), fd2(k)]
    out = ["frames %d" % n,
           "elements 7",
           "otherdata 4",
           "time hip_flexion_gcv_10 knee_flexion_gcv_10 hip_flexion_vel_bogus "
           "knee_flexion_vel_bogus hip_flexion_acc_bogus knee_flexion_acc_bogus"]
    for i in range(n):
        out.append(" ".join("%.6f" % c[i] for c in cols))
    return "\n".join(out) + "\n"


def main(argv):
    outdir = os.path.join(ROOT, "data")
    check = False
    for a in argv[1:]:
        if a == "--check":
            check = True
        elif a.startswith("-"):
            sys.stderr.write("usage: make_kick_data.py [--check] [OUTDIR]\n")
            return 1
        else:
            outdir = a
    rows = simulate()
    files = {"kick.mot": kick_mot(rows), "inverse.ktx": inverse_ktx(rows)}
    status = 0
    for name, text in files.items():
        path = os.path.join(outdir, name)
        if check:
            try:
                with open(path, "rb") as f:
                    same = f.read() == text.encode("ascii")
            except OSError:
                same = False
            if not same:
                sys.stderr.write("%s differs from a rebuild\n" % path)
                status = 1
        else:
            tmp = path + ".tmp"
            with open(tmp, "wb") as f:
                f.write(text.encode("ascii"))
            os.replace(tmp, path)
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv))
