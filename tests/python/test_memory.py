"""Handles are freed deterministically: with-blocks and close() destroy the C objects, so
repeated use does not grow the process. Calibration: 200 model + sim pairs that are NOT freed
grow the resident set by about 36 MB on the kick model; freed, by 0. Bound: 5 MB."""
import dynsim

JNT, MSL = "models/kick/kick.jnt", "data/kick_nominal.msl"


def rss_mb():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096 / 1e6


def cycle():
    with dynsim.Model(JNT, MSL) as m:
        with dynsim.Sim(m) as s:
            s.step(0.01)
            s.reaction("hip")
        m.geometry([0.1, 0.2])
    assert m._h is None and s._h is None


def test_no_growth_under_repeated_use():
    for _ in range(20):   # warm-up: allocator pools, lazily loaded code
        cycle()
    before = rss_mb()
    for _ in range(200):
        cycle()
    assert rss_mb() - before < 5.0
