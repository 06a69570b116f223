#!/usr/bin/env python3
"""make_chain_model.py -- write a SIMM joint file of a planar chain of N identical pin links
(0.1 m, 1 kg, hanging from the ground, each gencoord starting at 20 deg), for the
per-coordinate slope of benchmarks/README.md (the same chain as tests/analytic/chain100_test.c,
with a start off the rest pose so it swings).

  python3 scripts/make_chain_model.py N OUT.jnt
"""
import sys


def main():
    n, out = int(sys.argv[1]), sys.argv[2]
    lines = ["name chain%d" % n, "gravity -Y", "beginsegment ground", "endsegment"]
    for i in range(n):
        lines += ["beginsegment l%d" % i, "mass 1.0", "masscenter 0 -0.05 0",
                  "inertia 0.001 0 0 0 0.0001 0 0 0 0.001", "endsegment"]
    for i in range(n):
        lines += ["beginjoint j%d" % i,
                  "segments %s l%d" % ("l%d" % (i - 1) if i else "ground", i),
                  "order t r1 r2 r3", "axis1 1 0 0", "axis2 0 1 0", "axis3 0 0 1",
                  "tx constant 0", "ty constant %g" % (-0.1 if i else 0.0), "tz constant 0",
                  "r1 constant 0", "r2 constant 0", "r3 function f1(q%d)" % i, "endjoint"]
    for i in range(n):
        lines += ["begingencoord q%d" % i, "range -180 180", "default_value 20",
                  "endgencoord"]
    lines += ["beginfunction f1", "(-360,-360)", "(360,360)", "endfunction"]
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
