#!/usr/bin/env python3
"""mot_diff.py A.mot B.mot COL[,COL...] -- largest |A - B| per column over the rows both files
share by time (Python 3 standard library; used by the lab script and tests/cli/run_torques.sh).
Prints "COL max_abs_diff at_time" per column, then "worst VALUE"."""
import sys


def read(path):
    lines = open(path).read().split("\n")
    i = lines.index("endheader") + 1
    while not lines[i].strip():
        i += 1
    names = lines[i].split()
    rows = [list(map(float, l.split())) for l in lines[i + 1:] if l.strip()]
    return names, rows


def main(argv):
    if len(argv) != 4:
        sys.stderr.write(__doc__)
        return 1
    na, ra = read(argv[1])
    nb, rb = read(argv[2])
    tb = {round(r[nb.index("time")], 9): r for r in rb}
    worst = 0.0
    for col in argv[3].split(","):
        ia, ib = na.index(col), nb.index(col)
        best = (0.0, None)
        for r in ra:
            t = round(r[na.index("time")], 9)
            if t in tb:
                d = abs(r[ia] - tb[t][ib])
                if d >= best[0]:
                    best = (d, t)
        print("%s %.6g %s" % (col, best[0], best[1]))
        worst = max(worst, best[0])
    print("worst %.6g" % worst)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
