#!/usr/bin/env python3
"""msl_subset.py -- copy a SIMM muscle file keeping only its first N muscles (defaultmuscle and
everything outside muscle blocks kept), for the per-muscle slope of benchmarks/README.md.

  python3 scripts/msl_subset.py IN.msl N OUT.msl
"""
import re
import sys


def main():
    src, n, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    text = open(src).read()
    parts = re.split(r"(?m)^(beginmuscle .*?^endmuscle[^\n]*\n)", text, flags=re.S)
    kept, count = [], 0
    for p in parts:
        m = re.match(r"beginmuscle (\S+)", p)
        if m and m.group(1) != "defaultmuscle":
            count += 1
            if count > n:
                continue
        kept.append(p)
    if count < n:
        sys.exit("msl_subset.py: %s has %d muscles, fewer than %d" % (src, count, n))
    open(out, "w").write("".join(kept))


if __name__ == "__main__":
    main()
