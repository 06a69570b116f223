#!/usr/bin/env python3
"""make_body_model.py -- write models/body40/: a full-body-sized SIMM model for benchmarks.

The size of SIMM's own full-body dynamic model (40 gencoords, 88 muscles), which cannot be
bundled. It is a benchmark case, not an anatomical model: the segment masses and joint
centres are round adult values patterned on the kick's leg (models/kick), the muscle points
are placed by simple rules along the segments, and the muscle parameters are derived from the
path length at the default pose (optimal fibre 45 %, tendon slack 55 %), so every muscle starts
near its optimal length.

  pelvis     6 gencoords (three translations, three rotations) to the ground: free-floating
  each leg   hip 3, the kick's knee (spline translations, kinematic patella) 1, ankle 1,
             subtalar 1, toes 1
  lumbar 3, neck 3
  each arm   shoulder 3, elbow 1, forearm rotation 1, wrist 2
  muscles    26 per leg (the kick's 7 with their Delp 1990 paths, 19 more), 12 trunk and neck,
             12 per arm; 2 to 5 points each; every third muscle (30) gets an excitation
             pulse, 0.1-0.4 s or 0.4-0.7 s

The knee and patella functions are copied from models/kick/kick.jnt; the joint stops are the
kick's knee stop scaled by the inertia each joint stops (stop_functions); the
default muscle (curves, model 8 dynamics) from models/kick/kick.msl, so both models read alike.

  python3 scripts/make_body_model.py [outdir]     (default models/body40, run from the repo root)
"""
import math
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def read(path):
    with open(os.path.join(ROOT, path)) as f:
        return f.read()


def function_block(text, name):
    m = re.search(r"beginfunction %s\n.*?endfunction\n" % name, text, re.S)
    return m.group(0)


def knots(block):
    return [tuple(float(v) for v in p) for p in re.findall(r"\(([-\d.]+),\s*([-\d.]+)\)", block)]


def interp(pts, x):
    """piecewise-linear reading of a function's knots (only used to size the muscles)"""
    for (x0, y0), (x1, y1) in zip(pts, pts[1:]):
        if x0 <= x <= x1:
            return y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    return pts[0][1] if x < pts[0][0] else pts[-1][1]


KICK_JNT = read("models/kick/kick.jnt")
KICK_MSL = read("models/kick/kick.msl")
KNEE_FUNCS = {n: function_block(KICK_JNT, n) for n in ("f10", "f11", "f20", "f21", "f22")}
STOP_FUNCS = {"f30": function_block(KICK_JNT, "f30")}

# ---- segments: name, mass (kg), mass centre (m), principal inertia (kg m^2) ----
SEGMENTS = [("ground", 0.0, (0, 0, 0), (0, 0, 0)),
            ("pelvis", 11.777, (-0.0707, 0, 0), (0.1028, 0.0871, 0.0579)),
            ("torso", 26.8266, (-0.03, 0.32, 0), (1.4745, 0.7555, 1.4314)),
            ("head", 5.0, (0.02, 0.10, 0), (0.03, 0.02, 0.03))]
for side in "rl":
    SEGMENTS += [("femur_" + side, 9.3014, (0, -0.17, 0), (0.1339, 0.0351, 0.1412)),
                 ("tibia_" + side, 3.7075, (0, -0.1867, 0), (0.0504, 0.0051, 0.0511)),
                 ("patella_" + side, 0.0, (0, 0, 0), (0, 0, 0)),
                 ("talus_" + side, 0.1, (0, 0, 0), (0.001, 0.001, 0.001)),
                 ("calcn_" + side, 1.25, (0.1, 0.03, 0), (0.0014, 0.0039, 0.0041)),
                 ("toes_" + side, 0.2166, (0.0346, 0.006, -0.0175), (0.0001, 0.0002, 0.0001)),
                 ("humerus_" + side, 2.0325, (0, -0.1645, 0), (0.0119, 0.0041, 0.0134)),
                 ("ulna_" + side, 0.6075, (0, -0.1205, 0), (0.0030, 0.0006, 0.0032)),
                 ("radius_" + side, 0.6075, (0, -0.1205, 0), (0.0030, 0.0006, 0.0032)),
                 ("hand_" + side, 0.4575, (0, -0.068, 0), (0.0009, 0.0005, 0.0013))]


def mirror(v, side):
    return (v[0], v[1], -v[2]) if side == "l" else tuple(v)


# ---- joints: name, parent, child, translation (constant m or knee functions), rotations ----
# rotations: list of (axis, gencoord or None) in the order applied after the translation
GENCOORDS = []  # name, range (deg or m), default, translational


def gc(name, lo, hi, default=0.0, trans=False):
    GENCOORDS.append((name, lo, hi, default, trans))
    return name


JOINTS = [("ground_pelvis", "ground", "pelvis",
           [gc("pelvis_tx", -10, 10, 0, True), gc("pelvis_ty", -10, 10, 1.0, True),
            gc("pelvis_tz", -10, 10, 0, True)],
           [((0, 0, 1), gc("pelvis_tilt", -90, 90)), ((1, 0, 0), gc("pelvis_list", -90, 90)),
            ((0, 1, 0), gc("pelvis_rotation", -90, 90))]),
          ("lumbar", "pelvis", "torso", (-0.1007, 0.0815, 0),
           [((0, 0, 1), gc("lumbar_extension", -90, 90)),
            ((1, 0, 0), gc("lumbar_bending", -90, 90)),
            ((0, 1, 0), gc("lumbar_rotation", -90, 90))]),
          ("neck", "torso", "head", (0, 0.45, 0),
           [((0, 0, 1), gc("neck_extension", -90, 90)), ((1, 0, 0), gc("neck_bending", -90, 90)),
            ((0, 1, 0), gc("neck_rotation", -90, 90))])]
for side in "rl":
    s = "_" + side
    sg = -1 if side == "l" else 1
    JOINTS += [
        ("hip" + s, "pelvis", "femur" + s, mirror((-0.0707, -0.0661, 0.0835), side),
         [((0, 0, 1), gc("hip_flexion" + s, -30, 120, 10)),
          ((sg, 0, 0), gc("hip_adduction" + s, -50, 30)),
          ((0, sg, 0), gc("hip_rotation" + s, -40, 40))]),
        ("knee" + s, "femur" + s, "tibia" + s, ("f10", "f11", 0.0),
         [((0, 0, -1), gc("knee_flexion" + s, 0, 120, 20))]),
        ("tib_pat" + s, "tibia" + s, "patella" + s, ("f20", "f21", 0.0024 * sg),
         [((0, 0, 1), "f22")]),
        ("ankle" + s, "tibia" + s, "talus" + s, (0, -0.43, 0),
         [((0, 0, 1), gc("ankle_angle" + s, -40, 30))]),
        ("subtalar" + s, "talus" + s, "calcn" + s, mirror((-0.04877, -0.04195, 0.00792), side),
         [(mirror((0.7872, 0.6047, -0.1219), side), gc("subtalar_angle" + s, -20, 20))]),
        ("mtp" + s, "calcn" + s, "toes" + s, mirror((0.1788, -0.002, 0.00108), side),
         [((0, 0, 1), gc("mtp_angle" + s, -30, 30))]),
        ("shoulder" + s, "torso", "humerus" + s, mirror((0.003, 0.372, 0.17), side),
         [((0, 0, 1), gc("shoulder_flexion" + s, -90, 150, 10)),
          ((sg, 0, 0), gc("shoulder_adduction" + s, -120, 60, -10)),
          ((0, sg, 0), gc("shoulder_rotation" + s, -90, 90))]),
        ("elbow" + s, "humerus" + s, "ulna" + s, mirror((0.013, -0.286, -0.0096), side),
         [((0, 0, 1), gc("elbow_flexion" + s, 0, 150, 30))]),
        ("radioulnar" + s, "ulna" + s, "radius" + s, mirror((-0.0067, -0.013, 0.026), side),
         [((0, sg, 0), gc("pro_sup" + s, -90, 90))]),
        ("wrist" + s, "radius" + s, "hand" + s, mirror((-0.0088, -0.2358, 0.0136), side),
         [((0, 0, 1), gc("wrist_flexion" + s, -70, 70)),
          ((sg, 0, 0), gc("wrist_deviation" + s, -25, 35))])]


# ---- forward kinematics at the default pose (sizes the muscles) ----
def rot(axis, deg):
    n = math.sqrt(sum(a * a for a in axis))
    x, y, z = (a / n for a in axis)
    c, s, t = math.cos(math.radians(deg)), math.sin(math.radians(deg)), 1 - math.cos(math.radians(deg))
    return [[t * x * x + c, t * x * y - s * z, t * x * z + s * y],
            [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
            [t * x * z - s * y, t * y * z + s * x, t * z * z + c]]


def mul(A, B):
    return [[sum(A[i][k] * B[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def apply(R, v):
    return tuple(sum(R[i][k] * v[k] for k in range(3)) for i in range(3))


DEFAULT = {g[0]: g[3] for g in GENCOORDS}
POSE = {"ground": ([[1, 0, 0], [0, 1, 0], [0, 0, 1]], (0.0, 0.0, 0.0))}
for name, parent, child, trans, rots in JOINTS:
    knee = "knee_flexion_" + child[-1]

    def dof(v):
        if isinstance(v, str):
            if v in DEFAULT:
                return DEFAULT[v]
            return interp(knots(KNEE_FUNCS[v]), DEFAULT[knee])
        return v
    t = tuple(dof(v) for v in trans)
    R = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    for axis, g in rots:
        R = mul(R, rot(axis, dof(g)))
    Rp, pp = POSE[parent]
    POSE[child] = (mul(Rp, R), tuple(a + b for a, b in zip(pp, apply(Rp, t))))


def distal_segments(seg):
    """seg and every segment below it"""
    out = [seg]
    for _, parent, child, _, _ in JOINTS:
        if parent in out and child not in out:
            out.append(child)
    return out


SEG = {name: (mass, com, inertia) for name, mass, com, inertia in SEGMENTS}


def axis_inertia(joint_child, axis):
    """moment of inertia (kg m^2) of the segments distal to a joint about its axis (a unit
    vector in the child's frame) through the child's origin, at the default pose"""
    R0, o = POSE[joint_child]
    n = math.sqrt(sum(a * a for a in axis))
    a = apply(R0, tuple(v / n for v in axis))
    total = 0.0
    for seg in distal_segments(joint_child):
        mass, com, inertia = SEG[seg]
        R, _ = POSE[seg]
        d = tuple(x - y for x, y in zip(ground_point(seg, com), o))
        along = sum(x * y for x, y in zip(d, a))
        # a^T R diag(I) R^T a + m (|d|^2 - (d.a)^2)
        la = [sum(R[k][i] * a[k] for k in range(3)) for i in range(3)]
        total += sum(inertia[i] * la[i] ** 2 for i in range(3))
        total += mass * (sum(x * x for x in d) - along * along)
    return total


def ground_point(seg, p):
    R, o = POSE[seg]
    return tuple(a + b for a, b in zip(o, apply(R, p)))


# ---- muscles: (name, [(segment, point, ranges)], max force N, pennation deg) ----
MUSCLES = []


def kick_muscles(side):
    """the kick's seven muscles with their points (models/kick/kick.msl), on this side"""
    out = []
    for m in re.finditer(r"beginmuscle (\w+)\n(.*?)endmuscle", KICK_MSL, re.S):
        if m.group(1) == "defaultmuscle":
            continue
        body = m.group(2)
        pts = []
        for line in re.search(r"beginpoints\n(.*?)endpoints", body, re.S).group(1).splitlines():
            w = line.split()
            seg = w[4] + ("" if w[4] == "pelvis" else "_" + side)
            rng = None
            if "ranges" in w:
                lo, hi = re.search(r"\(([-\d.]+),\s*([-\d.]+)\)", line).groups()
                rng = ("knee_flexion_" + side, float(lo), float(hi))
            pts.append((seg, mirror(tuple(float(v) for v in w[:3]), side), rng))
        force = float(re.search(r"max_force ([\d.]+)", body).group(1))
        pen = float(re.search(r"pennation_angle ([\d.]+)", body).group(1))
        out.append((m.group(1) + "_" + side, pts, force, pen))
    return out


# leg muscles beyond the kick's: segments and points (right side), by simple placement rules
LEG_MORE = [
    ("glut_max1", [("pelvis", (-0.1195, 0.0612, 0.07)), ("pelvis", (-0.1291, 0.0012, 0.0886)),
                   ("femur", (-0.0457, -0.0248, 0.0392)), ("femur", (-0.0277, -0.0566, 0.047))], 573, 5),
    ("glut_max3", [("pelvis", (-0.1556, -0.0314, 0.0058)), ("pelvis", (-0.1529, -0.1052, 0.0403)),
                   ("femur", (-0.0299, -0.1041, 0.0135)), ("femur", (-0.006, -0.1419, 0.0411))], 510, 5),
    ("glut_med1", [("pelvis", (-0.0408, 0.0304, 0.1209)), ("femur", (-0.0218, -0.0117, 0.0555))], 819, 8),
    ("glut_med2", [("pelvis", (-0.0855, 0.0445, 0.0766)), ("femur", (-0.0258, -0.0058, 0.0527))], 573, 0),
    ("glut_med3", [("pelvis", (-0.1223, 0.0105, 0.0648)), ("femur", (-0.0309, -0.0047, 0.0518))], 653, 19),
    ("glut_min", [("pelvis", (-0.0467, -0.0008, 0.1056)), ("femur", (-0.0072, -0.0104, 0.056))], 270, 10),
    ("add_long", [("pelvis", (-0.0316, -0.0836, 0.0169)), ("femur", (0.005, -0.2111, 0.0234))], 627, 6),
    ("add_brev", [("pelvis", (-0.0587, -0.0915, 0.0164)), ("femur", (0.0009, -0.1196, 0.0294))], 429, 0),
    ("add_mag", [("pelvis", (-0.0732, -0.1174, 0.0255)), ("femur", (-0.0045, -0.1211, 0.0339)),
                 ("femur", (0.0054, -0.2285, 0.0227))], 1192, 5),
    ("gracilis", [("pelvis", (-0.0563, -0.1038, 0.0079)), ("tibia", (-0.0154, -0.0475, -0.0358)),
                  ("tibia", (0.006, -0.0836, -0.0228))], 162, 3),
    ("sartorius", [("pelvis", (-0.0153, -0.0013, 0.1242)), ("femur", (-0.003, -0.3568, -0.0421)),
                   ("tibia", (-0.0056, -0.0419, -0.0399)), ("tibia", (0.006, -0.0589, -0.0383)),
                   ("tibia", (0.0243, -0.084, -0.0252))], 156, 0),
    ("semimem", [("pelvis", (-0.1192, -0.1015, 0.0695)), ("tibia", (-0.0243, -0.0536, -0.0194))], 1288, 15),
    ("semiten", [("pelvis", (-0.1237, -0.1043, 0.0603)), ("tibia", (-0.0314, -0.0545, -0.0146)),
                 ("tibia", (-0.0113, -0.0746, -0.0245)), ("tibia", (0.0027, -0.0956, -0.0193))], 410, 12),
    ("lat_gas", [("femur", (-0.0155, -0.3946, 0.0272)), ("femur", (-0.0254, -0.4018, 0.0274)),
                 ("tibia", (-0.0242, -0.0481, 0.0235)), ("calcn", (0.0044, 0.031, -0.0053))], 488, 8),
    ("soleus", [("tibia", (-0.0024, -0.1533, 0.0071)), ("calcn", (0.0044, 0.031, -0.0053))], 2839, 25),
    ("tib_ant", [("tibia", (0.0179, -0.1624, 0.0115)), ("tibia", (0.0329, -0.3951, -0.0177)),
                 ("calcn", (0.1166, 0.0178, -0.0305))], 1000, 5),
    ("tib_post", [("tibia", (-0.0094, -0.1348, 0.0019)), ("tibia", (-0.0144, -0.4051, -0.0229)),
                  ("calcn", (0.0417, 0.0334, -0.0286)), ("calcn", (0.0772, 0.0159, -0.0281))], 1270, 12),
    ("per_long", [("tibia", (0.0005, -0.1568, 0.0362)), ("tibia", (-0.0207, -0.4205, 0.0286)),
                  ("calcn", (0.0438, 0.023, 0.0221)), ("calcn", (0.0681, 0.0106, 0.0284)),
                  ("calcn", (0.0852, 0.0069, 0.0118))], 754, 10),
    ("ext_dig", [("tibia", (0.0032, -0.1381, 0.0276)), ("tibia", (0.0289, -0.4007, 0.0072)),
                 ("calcn", (0.0922, 0.0388, -0.0001)), ("toes", (0.0044, 0.0072, 0.0101))], 512, 8)]

TRUNK = [  # (name, points (segment, point) right side)
    ("erector_spinae", [("pelvis", (-0.14, 0.04, 0.03)), ("torso", (-0.09, 0.05, 0.03)),
                        ("torso", (-0.08, 0.25, 0.03))], 2500, 0),
    ("rect_abd", [("pelvis", (0.0, -0.03, 0.02)), ("torso", (0.08, 0.08, 0.03)),
                  ("torso", (0.1, 0.28, 0.05))], 800, 0),
    ("ext_obl", [("pelvis", (0.0, 0.05, 0.13)), ("torso", (0.05, 0.25, 0.12))], 900, 0),
    ("int_obl", [("pelvis", (-0.05, 0.06, 0.12)), ("torso", (0.07, 0.20, 0.05))], 900, 0),
    ("splenius", [("torso", (-0.06, 0.38, 0.02)), ("head", (-0.06, 0.08, 0.04))], 300, 0),
    ("sternomastoid", [("torso", (0.06, 0.38, 0.03)), ("head", (-0.01, 0.05, 0.05))], 300, 0)]

ARM = [
    ("delt_ant", [("torso", (0.03, 0.41, 0.14)), ("humerus", (0.01, -0.05, 0.02)),
                  ("humerus", (0.0046, -0.1037, 0.0077))], 1142, 22),
    ("delt_mid", [("torso", (0.0, 0.43, 0.19)), ("humerus", (0.0, -0.03, 0.03)),
                  ("humerus", (0.0046, -0.1037, 0.0077))], 1142, 15),
    ("delt_post", [("torso", (-0.07, 0.41, 0.15)), ("humerus", (-0.02, -0.04, 0.02)),
                   ("humerus", (0.0046, -0.1037, 0.0077))], 259, 18),
    ("pec_major", [("torso", (0.1, 0.3, 0.04)), ("humerus", (0.016, -0.04, 0.005))], 1000, 17),
    ("lat_dorsi", [("pelvis", (-0.12, 0.08, 0.04)), ("torso", (-0.09, 0.2, 0.1)),
                   ("humerus", (0.002, -0.05, -0.01))], 1129, 25),
    ("bic_long", [("torso", (0.02, 0.39, 0.15)), ("humerus", (0.021, -0.028, 0.003)),
                  ("humerus", (0.024, -0.22, -0.01)), ("radius", (0.0, -0.04, -0.002))], 625, 0),
    ("bic_short", [("torso", (0.04, 0.37, 0.14)), ("humerus", (0.012, -0.084, -0.02)),
                   ("humerus", (0.023, -0.22, -0.013)), ("radius", (0.0, -0.04, -0.002))], 435, 0),
    ("tri_long", [("torso", (-0.04, 0.34, 0.16)), ("humerus", (-0.023, -0.12, -0.01)),
                  ("humerus", (-0.03, -0.26, -0.012)), ("ulna", (-0.022, 0.01, -0.001))], 798, 10),
    ("tri_lat", [("humerus", (-0.006, -0.127, 0.004)), ("humerus", (-0.026, -0.26, -0.012)),
                 ("ulna", (-0.022, 0.01, -0.001))], 624, 9),
    ("brachialis", [("humerus", (0.007, -0.17, -0.002)), ("ulna", (-0.003, -0.04, -0.0014))], 987, 0),
    ("pron_teres", [("humerus", (0.004, -0.275, -0.038)), ("radius", (0.01, -0.11, 0.005))], 566, 10),
    ("flex_carpi", [("humerus", (0.002, -0.28, -0.04)), ("radius", (0.01, -0.2, -0.005)),
                    ("hand", (0.0, -0.01, -0.01))], 407, 3)]


def add(name, pts, force, pen):
    MUSCLES.append((name, pts, force, pen))


for side in "rl":
    for m in kick_muscles(side):
        add(*m)
    for name, pts, force, pen in LEG_MORE:
        add(name + "_" + side,
            [(seg + ("" if seg == "pelvis" else "_" + side), mirror(p, side), None)
             for seg, p in pts], force, pen)
for side in "rl":
    for name, pts, force, pen in TRUNK:
        add(name + "_" + side, [(seg, mirror(p, side), None) for seg, p in pts], force, pen)
for side in "rl":
    for name, pts, force, pen in ARM:
        add(name + "_" + side,
            [(seg + ("" if seg in ("torso", "pelvis") else "_" + side), mirror(p, side), None)
             for seg, p in pts], force, pen)

assert len(GENCOORDS) == 40, len(GENCOORDS)
assert len(MUSCLES) == 88, len(MUSCLES)
assert all(2 <= len(m[1]) <= 5 for m in MUSCLES)


def active_length(pts):
    """path length at the default pose over the active points"""
    L, prev = 0.0, None
    for seg, p, rng in pts:
        if rng and not (rng[1] <= DEFAULT[rng[0]] <= rng[2]):
            continue
        g = ground_point(seg, p)
        if prev:
            L += math.dist(prev, g)
        prev = g
    return L


def fmt(v):
    return "%.6g" % v


def stop_functions():
    """gencoord -> (function name, scale, distal inertia): the stiffness of a joint stop in
    proportion to what it stops. The kick's stops were sized for a knee and a hip (f30,
    200 N m/deg, the OpenSim soccer-kick knee_stop_r; f31, 50 N m/deg), which stop a shank
    and foot (0.5 kg m^2 about the knee here) or a whole leg. Copied onto a hand (about
    3e-3 kg m^2) or the toes (4e-4 kg m^2) the same spring rings at sqrt(k / I), 10 to 40
    times the knee stop's 24 Hz: the passive pull of a lone extensor or pronator pressed those
    segments into their stops, where they bounced for the whole run and set CVODE's step
    (benchmarks/README.md, session 5). Here each stop is f30 scaled by the inertia distal to
    the joint about its axis over the knee's (at most 1): every stop rings at the knee stop's
    frequency or slower and penetrates about as far for the torque it resists per unit
    inertia."""
    i_ref = axis_inertia("tibia_r", (0, 0, -1))
    out, n = {}, 100
    for name, parent, child, trans, rots in JOINTS:
        for axis, g in rots:
            if g in DEFAULT:
                inertia = axis_inertia(child, axis)
                out[g] = ("f%d" % n, min(1.0, inertia / i_ref), inertia)
                n += 1
    return out


def scaled_function(block, name, scale):
    lines = ["beginfunction " + name]
    for x, y in knots(block):
        lines.append("(%s, %s)" % (fmt(x), fmt(y * scale)))
    return "\n".join(lines + ["endfunction", ""])


STOPS = stop_functions()


def write_jnt(path):
    out = ["/* body40.jnt -- written by scripts/make_body_model.py: a benchmark model of the size",
           "   of SIMM's full-body dynamic model (40 gencoords). Not an anatomical model; see",
           "   models/README.md. Units: m, kg, kg m^2, degrees. */", "",
           "name body40", "", "gravity -Y", ""]
    for name, mass, com, inertia in SEGMENTS:
        out += ["beginsegment " + name, "mass " + fmt(mass),
                "masscenter " + " ".join(fmt(v) for v in com),
                "inertia %s 0.0 0.0  0.0 %s 0.0  0.0 0.0 %s" % tuple(fmt(v) for v in inertia),
                "endsegment", ""]
    for name, parent, child, trans, rots in JOINTS:
        out += ["beginjoint " + name, "segments %s %s" % (parent, child),
                "order t " + " ".join("r%d" % (k + 1) for k in range(3))]
        axes = [a for a, _ in rots] + [(1, 0, 0), (0, 1, 0), (0, 0, 1)][len(rots):]
        for k in range(3):
            out.append("axis%d %s" % (k + 1, " ".join(fmt(v) for v in axes[k])))
        for k, c in enumerate("xyz"):
            v = trans[k]
            if isinstance(v, str) and v in DEFAULT:
                out.append("t%s function f2(%s)" % (c, v))
            elif isinstance(v, str):
                out.append("t%s function %s(%s)" % (c, v, "knee_flexion_" + child[-1]))
            else:
                out.append("t%s constant %s" % (c, fmt(v)))
        for k in range(3):
            if k >= len(rots):
                out.append("r%d constant 0.0" % (k + 1))
            elif rots[k][1] in DEFAULT:
                out.append("r%d function f1(%s)" % (k + 1, rots[k][1]))
            else:
                out.append("r%d function %s(%s)" % (k + 1, rots[k][1], "knee_flexion_" + child[-1]))
        out += ["endjoint", ""]
    for name, lo, hi, default, trans in GENCOORDS:
        out += ["begingencoord " + name, "range %s %s" % (fmt(lo), fmt(hi)),
                "default_value " + fmt(default)]
        if not trans:  # stops at both ends (stop_functions); translations free within +-10 m
            f = STOPS[name][0]
            out += ["clamped yes", "minrestraint " + f, "maxrestraint " + f]
        out += ["endgencoord", ""]
    out += ["/* rotational identity (deg) */", "beginfunction f1", "(-360.0, -360.0)",
            "(360.0, 360.0)", "endfunction", "",
            "/* translational identity (m) */", "beginfunction f2", "(-100.0, -100.0)",
            "(100.0, 100.0)", "endfunction", "",
            "/* knee and patella functions: copied from models/kick/kick.jnt */"]
    for block in KNEE_FUNCS.values():
        out.append(block)
    out.append("/* joint stops (scripts/make_body_model.py stop_functions): the kick's knee stop f30,")
    out.append("   200 N m/deg, scaled by the inertia distal to the joint about its axis over the")
    out.append("   knee's, at most 1 (every stop rings at the knee stop's frequency or slower) */")
    for name, (f, scale, inertia) in sorted(STOPS.items(), key=lambda kv: int(kv[1][0][1:])):
        out.append("/* %s: %.4g kg m^2 about the axis, scale %.4g */" % (name, inertia, scale))
        out.append(scaled_function(STOP_FUNCS["f30"], f, scale))
    with open(path, "w") as f:
        f.write("\n".join(out))


def write_msl(path):
    m = re.search(r"begindynamicparameters.*?enddynamicparameters\n", KICK_MSL, re.S)
    d = re.search(r"beginmuscle defaultmuscle\n.*?endmuscle\n", KICK_MSL, re.S)
    out = ["/* body40.msl -- written by scripts/make_body_model.py: 88 muscles of 2 to 5 points",
           "   for models/body40/body40.jnt. Default muscle copied from models/kick/kick.msl.",
           "   Optimal fibre length 45 % and tendon slack 55 % of the path length at the",
           "   default pose; every third muscle gets a pulse (0.1-0.4 s or 0.4-0.7 s). */", "",
           m.group(0), d.group(0)]
    for i, (name, pts, force, pen) in enumerate(MUSCLES):
        L = active_length(pts)
        out += ["beginmuscle " + name, "beginpoints"]
        for seg, p, rng in pts:
            line = "%s %s %s segment %s" % (fmt(p[0]), fmt(p[1]), fmt(p[2]), seg)
            if rng:
                line += " ranges 1 %s (%s, %s)" % (rng[0], fmt(rng[1]), fmt(rng[2]))
            out.append(line)
        out += ["endpoints", "max_force " + fmt(force),
                "optimal_fiber_length " + fmt(0.45 * L),
                "tendon_slack_length " + fmt(0.55 * L),
                "pennation_angle " + fmt(pen), "muscle_model 8"]
        if i % 3 == 0:  # two pulse windows, so the run has three excitation edges as the kick has four
            on = 0.1 if i % 2 == 0 else 0.4
            out += ["onset " + fmt(on), "offset " + fmt(on + 0.3),
                    "level " + fmt(0.2 + 0.1 * (i % 5))]
        else:
            out += ["onset 0.0", "offset 0.0", "level 0.0"]
        out += ["endmuscle", ""]
    with open(path, "w") as f:
        f.write("\n".join(out))


def main():
    outdir = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "models", "body40")
    os.makedirs(outdir, exist_ok=True)
    write_jnt(os.path.join(outdir, "body40.jnt"))
    write_msl(os.path.join(outdir, "body40.msl"))
    print("wrote %s: %d gencoords, %d segments, %d muscles" %
          (outdir, len(GENCOORDS), len(SEGMENTS), len(MUSCLES)))


if __name__ == "__main__":
    main()
