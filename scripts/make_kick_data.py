#!/usr/bin/env python3
"""make_kick_data.py -- regenerate data/kick.mot and data/inverse.ktx byte for byte.

Python 3 standard library only.  Usage (from anywhere):

    python3 scripts/make_kick_data.py            # rewrite data/kick.mot, data/inverse.ktx
    python3 scripts/make_kick_data.py --check    # exit 1 if the files differ from a rebuild
    python3 scripts/make_kick_data.py OUTDIR     # write the two files into OUTDIR instead

The nominal kick is a kinematic DESIGN, not a measurement (no public kick time history was
found, leg-model.md section 8): each joint angle is a constant plus a sum of minimum-jerk
steps

    q(t) = q0 + sum_i dq_i * s((t - t_i) / T_i),   s(x) = 10 x^3 - 15 x^4 + 6 x^5 on [0, 1],
                                                   s = 0 below, 1 above,

(Flash & Hogan 1985 minimum-jerk profile).  s has zero first and second derivatives at both
ends, so q, dq/dt and d2q/dt2 are continuous (C2) everywhere, also where steps overlap.
Peak speed of one step = 1.875 dq / T; peak acceleration = 5.7735 dq / T^2.

inverse.ktx = the kick sampled at 100 Hz (t = 0.00 .. 0.99 s) plus Gaussian noise
(sigma = 0.5 deg, seed 2003, Box-Muller on random.Random(seed).random(); per frame the hip
sample is drawn first, then the knee), plus four deliberately unusable "_bogus" columns.
See data/README.md.
"""
import math
import os
import random
import sys

# ---------------------------------------------------------------------------------------
# kick design (degrees, seconds); see data/README.md for the rationale of each phase
HIP0 = -5.0
HIP_STEPS = [  # (start t_i s, duration T_i s, change dq_i deg)
    (0.00, 0.30, -15.0),   # wind-up: hip extends from -5 to -20 deg
    (0.25, 0.60, +90.0),   # swing: hip flexion to +70 deg at 0.85 s (peak 281 deg/s)
]
KNEE0 = 40.0
KNEE_STEPS = [
    (0.00, 0.50, +55.0),   # wind-up: knee flexes from 40 to 95 deg at 0.50 s
    (0.50, 0.24, -88.0),   # knee extension to 7 deg at 0.74 s (peak 687.5 deg/s at 0.62 s)
    (0.74, 0.26, +15.0),   # follow-through: knee flexes to 22 deg at 1.0 s
]

SIGMA_DEG = 0.5
SEED = 2003
MOT_STEP_S = 0.01
MOT_ROWS = 101         # 0 .. 1 s
KTX_FRAMES = 100       # 0 .. 0.99 s at 100 Hz


def s_minjerk(x):
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    return x * x * x * (10.0 + x * (-15.0 + 6.0 * x))


def angle(q0, steps, t):
    return q0 + sum(dq * s_minjerk((t - t0) / T) for (t0, T, dq) in steps)


def hip(t):
    return angle(HIP0, HIP_STEPS, t)


def knee(t):
    return angle(KNEE0, KNEE_STEPS, t)


def kick_mot():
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
    for i in range(MOT_ROWS):
        t = i * MOT_STEP_S
        out.append("".join("%12.7f\t" % v for v in (t, hip(t), knee(t))))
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


def inverse_ktx():
    """data/inverse.ktx: spec 6.1 kinetics layout, noisy angles + bogus columns."""
    n = KTX_FRAMES
    t = [i * 0.01 for i in range(n)]
    eps = noise_pairs(n)
    h = [hip(t[i]) + eps[i][0] for i in range(n)]
    k = [knee(t[i]) + eps[i][1] for i in range(n)]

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
    here = os.path.dirname(os.path.abspath(__file__))
    outdir = os.path.join(here, "..", "data")
    check = False
    for a in argv[1:]:
        if a == "--check":
            check = True
        elif a.startswith("-"):
            sys.stderr.write("usage: make_kick_data.py [--check] [OUTDIR]\n")
            return 1
        else:
            outdir = a
    files = {"kick.mot": kick_mot(), "inverse.ktx": inverse_ktx()}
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
