"""kick_lab.py -- the 2003 kicking lab in Python, over libdynsim (python/dynsim).

    /usr/bin/python3 examples/kick_lab.py [--out lab_out_py] [--max-evals 400]

from the repository root: moment arms of the model, inverse dynamics of the measured kick
(net joint torques), a forward kick from the first-guess excitations, the hip reaction load
with its muscle share, and the excitation optimization (the library's search, then the
objective handed to an optimizer of our own). Plots go to the output directory as PNG
(matplotlib, no display needed); every number printed comes from the library.
"""
import argparse
import concurrent.futures
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import dynsim  # noqa: E402

JNT = "models/kick/kick.jnt"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="lab_out_py", help="output directory (default lab_out_py)")
    ap.add_argument("--max-evals", type=int, default=400, help="optimizer budget (default 400)")
    ap.add_argument("--threads", type=int, default=0, help="optimizer threads (0 = all cores)")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)

    # 1. the model and its moment arms at hip 0 deg, knee 60 deg
    with dynsim.Model(JNT, "models/kick/kick.msl") as m:
        lmt, r = m.geometry(np.radians([0.0, 60.0]))
        print("moment arms at hip 0, knee 60 deg (m):")
        for mu, row in zip(m.muscles, r):
            print("  %-11s L = %.4f  r_hip = %+.4f  r_knee = %+.4f" % (mu.name, lmt[mu.index], *row))

    # 2. inverse dynamics of the measured kick: exactly `dynsim run data/params_inverse.txt`
    inv = dynsim.run_params("data/params_inverse.txt", output_dir=a.out).motion
    for q in ("hip_flexion", "knee_flexion"):
        k = np.argmax(np.abs(inv[q + "_torque"]))
        print("peak %s torque %.1f N m at t = %.2f s" % (q, inv[q + "_torque"][k], inv["time"][k]))
    fig, ax = plt.subplots(2, 1, sharex=True)
    for q in ("hip_flexion", "knee_flexion"):
        ax[0].plot(inv["time"], inv[q], label=q)
        ax[1].plot(inv["time"], inv[q + "_torque"], label=q)
    ax[0].set_ylabel("angle (deg)")
    ax[1].set_ylabel("net joint torque (N m)")
    ax[1].set_xlabel("time (s)")
    ax[0].legend()
    fig.savefig(os.path.join(a.out, "inverse_torques.png"), dpi=100)

    # 3. the forward kick from the first guess (data/kick_guess.msl) against the nominal kick
    fwd = dynsim.run_params("data/params_forward.txt", output_dir=a.out).motion
    nominal = dynsim.read_mot("data/kick.mot")
    fig, ax = plt.subplots()
    for q in ("hip_flexion", "knee_flexion"):
        ax.plot(fwd["time"], fwd[q], label=q + " (first guess)")
        ax.plot(nominal["time"], nominal[q], "--", label=q + " (nominal)")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("angle (deg)")
    ax.legend()
    fig.savefig(os.path.join(a.out, "forward_vs_nominal.png"), dpi=100)

    # 4. hip reaction (bone-on-bone load on the femur, pelvis frame) and the muscles' share
    fig, ax = plt.subplots()
    for c, style in (("hip_reaction_x", "-"), ("hip_reaction_y", "-"),
                     ("hip_reaction_muscles_x", ":"), ("hip_reaction_muscles_y", ":")):
        ax.plot(fwd["time"], fwd[c], style, label=c)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("force (N)")
    ax.legend()
    fig.savefig(os.path.join(a.out, "hip_reactions.png"), dpi=100)
    print("peak hip contact load %.0f N" % np.max(fwd["hip_reaction_net"]))

    # 5. the optimization, as `dynsim optimize` (writes optimized.msl, optimized.mot, ...)
    res = dynsim.optimize("data/params_forward.txt", "data/kick.mot",
                          out_msl=os.path.join(a.out, "optimized.msl"),
                          max_evals=a.max_evals, threads=a.threads)
    print("optimized (%d evaluations): RMS %.2f deg" % (res["evaluations"], res["best"]["rms_deg"]))
    for i, mu in enumerate(res["muscles"]):
        print("  %-9s onset %.3f s  offset %.3f s  level %.2f" % (mu, *res["x"][3 * i:3 * i + 3]))
    opt = res["run"].motion
    fig, ax = plt.subplots()
    for q in ("hip_flexion", "knee_flexion"):
        ax.plot(opt["time"], opt[q], label=q + " (optimized)")
        ax.plot(nominal["time"], nominal[q], "--", label=q + " (nominal)")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("angle (deg)")
    ax.legend()
    fig.savefig(os.path.join(a.out, "optimized_vs_nominal.png"), dpi=100)

    # 6. the same objective for an optimizer of our own: a few rounds of a parallel random
    #    search around the best point (the Evaluator is thread-safe and releases the GIL)
    with dynsim.Evaluator("data/params_forward.txt", "data/kick.mot") as ev:
        rng = np.random.default_rng(1)
        best_x, best_f = res["x"], ev(res["x"])
        with concurrent.futures.ThreadPoolExecutor(max_workers=os.cpu_count()) as pool:
            for _ in range(3):
                xs = [best_x + rng.normal(0, 0.01, ev.nx) for _ in range(8)]
                for x, f in zip(xs, pool.map(ev, xs)):
                    if f < best_f:
                        best_x, best_f = x, f
        print("own search from there: objective %.3f deg" % best_f)
    print("plots in %s/" % a.out)


if __name__ == "__main__":
    main()
