"""Models, simulations, whole runs and files over libdynsim (see the package docstring)."""
import ctypes as C
import enum
import os
import weakref

import numpy as np

from . import _lib as L

try:  # pandas is optional: results are DataFrames when it is there, else dicts of arrays
    import pandas as _pd
except ImportError:  # pragma: no cover - exercised only without pandas
    _pd = None

# ---- status codes and errors -----------------------------------------------------------------
Status = enum.IntEnum("Status", [(n, v) for v, n in enumerate([
    "DYN_OK", "DYN_ERR_IO", "DYN_ERR_PARSE", "DYN_ERR_VALUE", "DYN_ERR_UNDEFINED",
    "DYN_ERR_DUPLICATE", "DYN_ERR_MISSING", "DYN_ERR_UNSUPPORTED", "DYN_ERR_BAD_ARG",
    "DYN_ERR_MODEL", "DYN_ERR_STEP", "DYN_ERR_CALLBACK", "DYN_ERR_NOMEM", "DYN_ERR_INTERNAL",
    "DYN_ERR_LIMIT", "DYN_ERR_DATA", "DYN_ERR_PREPROC"])])
Status.__doc__ = "dyn_status of dynsim.h (published values, never renumbered)."


class Error(Exception):
    """A failed library call: .code (Status), .file and .line (the input file and 1-based line
    the error is about; "" and 0 when they do not apply) and .message (what was expected and
    what was found). str(e) is "file:line: message", as the CLI prints it."""

    def __init__(self, code, file="", line=0, message=""):
        try:
            code = Status(code)
        except ValueError:
            pass
        self.code, self.file, self.line, self.message = code, file, line, message
        where = "%s:%d: " % (file, line) if file and line else (file + ": " if file else "")
        super().__init__(where + message)


def _raise(err, status=None):
    code = err.code if err.code else (status if status is not None else Status.DYN_ERR_INTERNAL)
    raise Error(code, err.file.decode(errors="replace"), err.line,
                err.message.decode(errors="replace"))


def _check(status, err):
    if status != 0:
        _raise(err, status)


def _b(s):
    return None if s is None else os.fsencode(s)


def _s(b):
    return None if b is None else b.decode(errors="replace")


def _dp(a):
    return a.ctypes.data_as(C.POINTER(C.c_double))


def _f64(a, shape=None, name="array"):
    a = np.ascontiguousarray(a, dtype=np.float64)
    if shape is not None and a.shape != shape:
        raise ValueError("%s: expected shape %s, found %s" % (name, shape, a.shape))
    return a


def _table(cols, names):
    """A DataFrame (pandas installed) or a dict of 1-D arrays, columns in order."""
    if _pd is not None:
        return _pd.DataFrame({n: c for n, c in zip(names, cols)}, columns=list(names))
    return {n: c for n, c in zip(names, cols)}


def version():
    """Version string of the loaded libdynsim, e.g. "0.1.0"."""
    return _s(L.lib().dyn_version_string())


# ---- model -----------------------------------------------------------------------------------
class _Rec:
    """A plain record of named facts (repr lists them)."""

    def __init__(self, **kw):
        self.__dict__.update(kw)

    def __repr__(self):
        return "%s(%s)" % (type(self).__name__,
                           ", ".join("%s=%r" % kv for kv in self.__dict__.items()))


class GenCoord(_Rec):
    """index, name, rotational, range (SI), default (SI), locked, clamped, joint."""


class Segment(_Rec):
    """index, name, mass (kg), com (m, segment frame), inertia (3x3, kg m^2), parent_joint,
    kinematic."""


class Joint(_Rec):
    """index, name, kind ("pin", "custom", ...), parent, child, nmobility, first_q."""


class Muscle(_Rec):
    """index, name, max_force (N), opt_fiber_length (m), tendon_slack_length (m), pennation
    (rad), law ("simm4"/"thelen2003"), pulse ((onset s, offset s, level) or None)."""


class _Closing:
    """A C handle's owner: `with` blocks and garbage collection both call close()."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        self.close()


class Model(_Closing):
    """A SIMM model: Model("kick.jnt", "kick.msl") (the muscle file may be None).

    Attributes gencoords, segments, joints, muscles (lists of records, in the C API's order),
    nq, nmuscle. Free it with close() or a with block; sims of it keep it alive."""

    def __init__(self, jnt, msl=None):
        self._lib = L.lib()
        err = L.Error_t()
        h = self._lib.dyn_model_load(_b(jnt), _b(msl), C.byref(err))
        if not h:
            _raise(err)
        self._h = h
        self._sims = weakref.WeakSet()
        lib = self._lib
        self.nq, self.nmuscle = lib.dyn_model_nq(h), lib.dyn_model_nmuscle(h)
        self.gencoords, self.segments, self.joints, self.muscles = [], [], [], []
        for i in range(self.nq):
            qi = L.QInfo()
            lib.dyn_model_get_q_info(h, i, C.byref(qi))
            self.gencoords.append(GenCoord(index=i, name=_s(lib.dyn_model_q_name(h, i)),
                                           rotational=bool(qi.rotational),
                                           range=(qi.range[0], qi.range[1]),
                                           default=qi.default_value, locked=bool(qi.locked),
                                           clamped=bool(qi.clamped), joint=qi.joint))
        for i in range(lib.dyn_model_nsegment(h)):
            si = L.SegmentInfo()
            lib.dyn_model_get_segment_info(h, i, C.byref(si))
            self.segments.append(Segment(index=i, name=_s(lib.dyn_model_segment_name(h, i)),
                                         mass=si.mass_kg, com=np.array(si.com_m[:]),
                                         inertia=np.array(si.inertia[:]).reshape(3, 3),
                                         parent_joint=si.parent_joint,
                                         kinematic=bool(si.kinematic)))
        for i in range(lib.dyn_model_njoint(h)):
            ji = L.JointInfo()
            lib.dyn_model_get_joint_info(h, i, C.byref(ji))
            self.joints.append(Joint(index=i, name=_s(lib.dyn_model_joint_name(h, i)),
                                     kind=_s(lib.dyn_joint_kind_name(ji.kind)), parent=ji.parent,
                                     child=ji.child, nmobility=ji.nmobility, first_q=ji.first_q))
        for i in range(self.nmuscle):
            mi = L.MuscleInfo()
            lib.dyn_model_get_muscle_info(h, i, C.byref(mi))
            pulse = (mi.onset_s, mi.offset_s, mi.level) if mi.has_pulse else None
            self.muscles.append(Muscle(index=i, name=_s(lib.dyn_model_muscle_name(h, i)),
                                       max_force=mi.max_force_N,
                                       opt_fiber_length=mi.opt_fiber_length_m,
                                       tendon_slack_length=mi.tendon_slack_length_m,
                                       pennation=mi.pennation_rad,
                                       law=_s(lib.dyn_muscle_law_name(mi.law)), pulse=pulse))

    # handles
    @property
    def handle(self):
        if not self._h:
            raise ValueError("model is closed")
        return self._h

    def close(self):
        """Free the model (and first every sim of it still open). Idempotent."""
        if getattr(self, "_h", None):
            for s in list(self._sims):
                s.close()
            self._lib.dyn_model_destroy(self._h)
            self._h = None

    # names
    @property
    def q_names(self):
        return [g.name for g in self.gencoords]

    @property
    def muscle_names(self):
        return [m.name for m in self.muscles]

    def _index(self, records, name_or_index, what):
        if isinstance(name_or_index, (int, np.integer)):
            return int(name_or_index)
        for r in records:
            if r.name == name_or_index:
                return r.index
        raise KeyError("no %s named %r" % (what, name_or_index))

    def joint_index(self, joint):
        return self._index(self.joints, joint, "joint")

    # methods
    def geometry(self, q):
        """Muscle-tendon lengths (nmuscle, m) and moment arms r = -dL/dq (nmuscle x nq) at the
        pose q (nq, rad or m)."""
        q = _f64(q, (self.nq,), "q")
        lmt = np.zeros(self.nmuscle)
        r = np.zeros((self.nmuscle, self.nq))
        err = L.Error_t()
        _check(self._lib.dyn_model_calc_muscle_geometry(self.handle, _dp(q), self.nq, _dp(lmt),
                                                        self.nmuscle, _dp(r), C.byref(err)), err)
        return lmt, r

    def energy(self, q, u):
        """Mechanical energy at the state (q, u) (nq each, rad or m and rad/s or m/s) as a dict
        of floats in J: "kinetic" (every body), "gravity" (-sum m g . c over the mass centres,
        zero at the ground origin), "restraint" (the gencoord restraints' potential from their
        defaults) and "total" (their sum). docs/model.md#energy-and-mass-centres."""
        q, u = _f64(q, (self.nq,), "q"), _f64(u, (self.nq,), "u")
        e = np.zeros(4)
        err = L.Error_t()
        _check(self._lib.dyn_model_calc_energy(self.handle, _dp(q), _dp(u), self.nq, _dp(e),
                                               C.byref(err)), err)
        return dict(zip(("kinetic", "gravity", "restraint", "total"), (float(x) for x in e)))

    def mass_centers(self, q, u=None):
        """Mass centres in ground at q (nq): pos ((nsegment + 1) x 3, m), row s the mass centre
        of segment s (its origin for a massless one), the last row the whole body's. With u
        (nq) also returns vel (same shape, m/s): (pos, vel); without it, pos alone."""
        q = _f64(q, (self.nq,), "q")
        ns = len(self.segments)
        pos = np.zeros((ns + 1, 3))
        vel = np.zeros((ns + 1, 3)) if u is not None else None
        uu = _f64(u, (self.nq,), "u") if u is not None else None
        err = L.Error_t()
        _check(self._lib.dyn_model_calc_mass_centers(
            self.handle, _dp(q), _dp(uu) if uu is not None else None, self.nq, _dp(pos),
            _dp(vel) if vel is not None else None, ns, C.byref(err)), err)
        return pos if u is None else (pos, vel)

    @property
    def is_planar(self):
        """True if the model moves in its x-y plane only (gravity without z, no varying tz,
        every varying rotation about z)."""
        return bool(self._lib.dyn_model_is_planar(self.handle))

    def muscle_index(self, muscle):
        return self._index(self.muscles, muscle, "muscle")

    def _nwrap(self, im):
        mi = L.MuscleInfo()
        ok = self._lib.dyn_model_get_muscle_info(self.handle, im, C.byref(mi)) == 0
        return mi.nwrap if ok else 0

    def wrap_names(self, muscle):
        """Names of the wrap objects muscle (name or index) lists, in its `wrapobject` order
        (empty for an index out of range)."""
        im = self.muscle_index(muscle)
        return [_s(self._lib.dyn_model_muscle_wrap_name(self.handle, im, k))
                for k in range(self._nwrap(im))]

    def excitation(self, muscle):
        """The muscle file's excitation function of muscle (name or index) as an Excitation
        (callable: e(x) evaluates it as the simulation does), or None when the muscle has
        none or an onset/offset/level pulse."""
        im = self.muscle_index(muscle)
        g = C.c_int(0)
        f = self._lib.dyn_model_muscle_excitation(self.handle, im, C.byref(g))
        if not f:
            return None
        return Excitation(self, f, bool(g.value))

    def muscle_wraps(self, q, muscle):
        """The wrap objects of muscle (name or index) at the pose q (nq):
        (names, wrapping, tangent): names (nwrap strings, `wrapobject` order), wrapping (nwrap
        bools, True where that object wraps the path at q) and tangent (nwrap x 2 x 3, m, in
        ground: where the path meets and leaves the surface; NaN when not wrapping).
        docs/formats.md#wrap-objects. Raises KeyError for an unknown name, Error for an index
        out of range."""
        q = _f64(q, (self.nq,), "q")
        names = self.wrap_names(muscle)
        im, nw = self.muscle_index(muscle), len(names)
        wrapping = np.zeros(nw, dtype=np.intc)
        tangent = np.zeros((nw, 2, 3))
        err = L.Error_t()
        _check(self._lib.dyn_model_calc_muscle_wraps(
            self.handle, _dp(q), self.nq, im, wrapping.ctypes.data_as(C.POINTER(C.c_int)),
            _dp(tangent), nw, C.byref(err)), err)
        return names, wrapping.astype(bool), tangent

    def _frames(self, q, qd, qdd):
        q = np.atleast_2d(_f64(q))
        n = q.shape[0]
        return n, _f64(q, (n, self.nq), "q"), _f64(np.atleast_2d(qd), (n, self.nq), "qd"), \
            _f64(np.atleast_2d(qdd), (n, self.nq), "qdd")

    def _inverse(self, q, qd, qdd, muscle_force, gravity, restraints, joint):
        n, q, qd, qdd = self._frames(q, qd, qdd)
        d = self._lib.dyn_inverse_def_default()
        d.include_gravity, d.include_restraints = int(gravity), int(restraints)
        if muscle_force is not None:
            mf = _f64(np.atleast_2d(muscle_force), (n, self.nmuscle), "muscle_force")
            d.muscle_force_N = _dp(mf)
        reac = None
        if joint is not None:
            reac = (L.Reaction * n)()
            d.reaction_joint = self.joint_index(joint)
            d.reactions = reac
        tau = np.zeros((n, self.nq))
        err = L.Error_t()
        _check(self._lib.dyn_model_calc_inverse_dynamics(
            self.handle, C.byref(d), n, _dp(q), _dp(qd), _dp(qdd), self.nq, _dp(tau),
            C.byref(err)), err)
        return tau, reac

    def inverse_dynamics(self, t, q, qd, qdd, muscle_force=None, gravity=True,
                         restraints=True):
        """Joint torques tau (nframe x nq, N m or N) that reproduce the motion q, qd, qdd (each
        nframe x nq, SI) at the times t (nframe, s; used only to label the rows):
        M(q) qdd + C(q, qd) - applied forces (gravity, restraints; muscle tensions when
        muscle_force, nframe x nmuscle N, is given)."""
        tau, _ = self._inverse(q, qd, qdd, muscle_force, gravity, restraints, None)
        return tau

    def reactions(self, joint, t, q, qd, qdd, muscle_force=None, gravity=True,
                  restraints=True):
        """Reaction load of one joint (name or index) per frame, with the inverse-dynamics
        torques applied. Returns a dict of arrays, each (nframe x 3) in the PARENT segment
        frame, N or N m: contact_force, contact_moment, resultant_force, gravity_part,
        inertial_part, external_part, muscle_part (contact = inertial + gravity + external +
        muscles), plus time (nframe) and tau (nframe x nq)."""
        tau, reac = self._inverse(q, qd, qdd, muscle_force, gravity, restraints, joint)
        out = {"time": np.asarray(t, dtype=float), "tau": tau}
        for f, _ in L.Reaction._fields_:
            key = f.rsplit("_", 1)[0]
            out[key] = np.array([list(getattr(r, f)) for r in reac])
        # the muscles' share, by the decomposition contact = inertial + gravity + external +
        # muscles (dynsim_model.h); zero when muscle_force is not given
        out["muscle_part"] = (out["contact_force"] - out["inertial_part"] - out["gravity_part"]
                              - out["external_part"])
        return out


# ---- simulation ------------------------------------------------------------------------------
class Excitation:
    """A muscle's excitation function from its muscle file (Model.excitation): kind
    ("natural_cubic", "linear", "step", "gcv"), x and y (knots, file units: time in s or, when
    gencoord is True, the gencoord in user units), and e(x) (a float, or an array for an array
    x) evaluating it as the library does. Valid while its model is open."""

    KINDS = ("natural_cubic", "linear", "step", "gcv")

    def __init__(self, model, f, gencoord):
        self._model, self._f, self.gencoord = model, f, gencoord
        c = f.contents
        self.kind = self.KINDS[c.kind] if 0 <= c.kind < len(self.KINDS) else str(c.kind)
        self.x = np.ctypeslib.as_array(c.x, (c.n,)).copy()
        self.y = np.ctypeslib.as_array(c.y, (c.n,)).copy()

    def __call__(self, x):
        self._model.handle  # raises if the model was closed
        ev = self._model._lib.dyn_function_eval
        xs = np.asarray(x, dtype=np.float64)
        out = np.array([ev(self._f, float(v), None, None) for v in xs.ravel()])
        return float(out[0]) if xs.ndim == 0 else out.reshape(xs.shape)

    def __repr__(self):
        return "Excitation(%s, %d knots%s)" % (self.kind, len(self.x),
                                               ", over a gencoord" if self.gencoord else "")


def pulses_to_excitation(model, pulses):
    """An excitation callable from {muscle: (onset_s, offset_s, level)}: e = level for
    onset <= t < offset, else 0 (muscle model 8); muscles not named get 0."""
    idx = [(model._index(model.muscles, m, "muscle"), p) for m, p in pulses.items()]

    def excite(t):
        e = np.zeros(model.nmuscle)
        for i, (on, off, lev) in idx:
            if on <= t < off:
                e[i] = lev
        return e
    # the jump times, which Sim declares to the library (dyn_sim_def.discontinuity_s) so that
    # the integrator stops exactly at each edge, as it does for the muscle file's own pulses
    excite.discontinuity_s = sorted({x for _, (on, off, lev) in idx if lev and off > on
                                     for x in (on, off)})
    return excite


def _excitation_cb(fn, keep):
    """Wrap a Python callable e = fn(t) into the C callback; exceptions become a non-zero
    return (DYN_ERR_CALLBACK), the exception kept in keep["exc"]."""
    def cb(t, n, e, _user):
        try:
            v = np.asarray(fn(t), dtype=float).reshape(-1)
            if v.shape[0] != n:
                raise ValueError("excitation: expected %d values, found %d" % (n, v.shape[0]))
            for i in range(n):
                e[i] = v[i]
            return 0
        except BaseException as exc:  # reported after the C call returns
            keep["exc"] = exc
            return 1
    c = L.EXCITATION_FN(cb)
    keep["cb"] = c
    return c


class Sim(_Closing):
    """A forward simulation of a Model.

    Sim(model, excitations=None, q0=None, u0=None, integrator=None, accuracy=None,
    muscles=True, t0=0.0): excitations is None (the muscle file's), a callable e(t) returning
    nmuscle values in [0, 1] (its jump times, s, may be given as an attribute
    e.discontinuity_s: the integrator then stops exactly at each), or pulses
    {muscle: (onset_s, offset_s, level)}, whose edges are declared that way. q0, u0 (nq, SI)
    default to the model's defaults and rest. .step(dt) advances; .run(t_end, dt) steps to
    t_end and returns a table (time, gencoords rad, <q>_vel rad/s, <muscle>_act, <muscle>_frc
    N) as a pandas DataFrame, or a dict of arrays without pandas."""

    def __init__(self, model, excitations=None, q0=None, u0=None, integrator=None,
                 accuracy=None, muscles=True, t0=0.0):
        self.model, self._lib, self._keep = model, model._lib, {}
        d = self._lib.dyn_sim_def_default()
        if isinstance(excitations, dict):
            excitations = pulses_to_excitation(model, excitations)
        if excitations is not None:
            d.excitation = _excitation_cb(excitations, self._keep)
            edges = getattr(excitations, "discontinuity_s", None)
            if edges:
                self._edges = _f64(edges, (len(edges),), "discontinuity_s")
                d.discontinuity_s, d.ndiscontinuity = _dp(self._edges), len(edges)
        if integrator is not None:
            d.integrator = _integrator(self._lib, integrator)
        if accuracy is not None:
            d.accuracy = accuracy
        d.muscles = int(bool(muscles))
        d.t0_s = t0
        if q0 is not None:
            self._q0 = _f64(q0, (model.nq,), "q0")
            d.q0 = _dp(self._q0)
        if u0 is not None:
            self._u0 = _f64(u0, (model.nq,), "u0")
            d.u0 = _dp(self._u0)
        err = L.Error_t()
        h = self._lib.dyn_sim_create(model.handle, C.byref(d), C.byref(err))
        if not h:
            self._reraise()
            _raise(err)
        self._h = h
        model._sims.add(self)

    def _reraise(self):
        exc = self._keep.pop("exc", None)
        if exc is not None:
            raise exc

    @property
    def handle(self):
        if not getattr(self, "_h", None):
            raise ValueError("sim is closed")
        return self._h

    def close(self):
        """Free the simulation. Idempotent."""
        if getattr(self, "_h", None):
            self._lib.dyn_sim_destroy(self._h)
            self._h = None

    @property
    def t(self):
        return self._lib.dyn_sim_time_s(self.handle)

    def _vec(self, fn, n):
        v = np.zeros(n)
        fn(self.handle, _dp(v), n)
        return v

    @property
    def q(self):
        return self._vec(self._lib.dyn_sim_get_q, self.model.nq)

    @property
    def u(self):
        return self._vec(self._lib.dyn_sim_get_u, self.model.nq)

    def muscle_states(self):
        """Dict of arrays (nmuscle): e, a, lm (m), vm (m/s), lmt (m), F (N)."""
        n = self.model.nmuscle
        ms = (L.MuscleState * max(n, 1))()
        self._lib.dyn_sim_get_muscle_states(self.handle, ms, n)
        return {f: np.array([getattr(ms[i], f) for i in range(n)]) for f, _ in L.MuscleState._fields_}

    def step(self, dt):
        """Advance by dt seconds; raises Error (the sim stays at its last good time)."""
        st = self._lib.dyn_sim_step(self.handle, dt)
        if st != 0:
            self._reraise()
            _raise(self._lib.dyn_sim_error(self.handle).contents, st)
        return self.t

    def reaction(self, joint):
        """Reaction load of a joint at the current state: dict of 3-vectors (see
        Model.reactions) plus muscles (nmuscle x 3, N), each muscle's share."""
        n = self.model.nmuscle
        r = L.Reaction()
        mp = np.zeros((max(n, 1), 3))
        st = self._lib.dyn_sim_calc_reaction(self.handle, self.model.joint_index(joint),
                                             C.byref(r), _dp(mp), n)
        if st != 0:
            _raise(self._lib.dyn_sim_error(self.handle).contents, st)
        out = {f.rsplit("_", 1)[0]: np.array(getattr(r, f)) for f, _ in L.Reaction._fields_}
        out["muscles"] = mp[:n]
        return out

    def run(self, t_end, dt):
        """Step by dt to t_end (within 1e-9 s) and return the table of every step, including
        the starting state as the first row."""
        m = self.model
        rows = []

        def record():
            ms = self.muscle_states()
            rows.append(np.concatenate([[self.t], self.q, self.u, ms["a"], ms["F"]]))
        record()
        while self.t < t_end - 1e-9:
            self.step(dt)
            record()
        data = np.array(rows)
        names = (["time"] + m.q_names + [n + "_vel" for n in m.q_names] +
                 [n + "_act" for n in m.muscle_names] + [n + "_frc" for n in m.muscle_names])
        return _table([data[:, i] for i in range(data.shape[1])], names)


def _integrator(lib, integrator):
    if isinstance(integrator, str):
        v = lib.dyn_integrator_from_name(integrator.encode())
        if v < 0:
            raise ValueError("unknown integrator %r (cvode, rk_merson, cpodes)" % integrator)
        return v
    return int(integrator)


# ---- files -----------------------------------------------------------------------------------
def _motion_table(mot):
    n, c = mot.nrow, mot.ncol
    data = np.ctypeslib.as_array(mot.data, shape=(n, c)).copy() if n * c else np.zeros((n, c))
    names = [_s(mot.colnames[i]) for i in range(c)]
    return _table([data[:, i] for i in range(c)], names)


def read_mot(path):
    """Read a motion file (.mot) into a table, values in file units (degrees as written)."""
    lib, mot, err = L.lib(), L.Motion(), L.Error_t()
    _check(lib.dyn_motion_read(_b(path), C.byref(mot), C.byref(err)), err)
    try:
        return _motion_table(mot)
    finally:
        lib.dyn_motion_free(C.byref(mot))


def _columns(table):
    names = [str(k) for k in table.keys()]
    data = np.column_stack([np.asarray(table[k], dtype=float) for k in table.keys()])
    return names, np.ascontiguousarray(data)


def write_mot(path, table, step=None, name=None):
    """Write a table (DataFrame or dict of columns, file units) as a Pipeline motion file;
    step (s) is the header's calc_derivatives, default the spacing of the time column."""
    names, data = _columns(table)
    if step is None:
        t = np.asarray(table["time"], dtype=float) if "time" in names else None
        step = float(t[1] - t[0]) if t is not None and len(t) > 1 else 0.0
    mot = L.Motion()
    cn = (C.c_char_p * len(names))(*[n.encode() for n in names])
    mot.name, mot.ncol, mot.nrow = _b(name), len(names), data.shape[0]
    mot.colnames, mot.data, mot.in_degrees, mot.otherdata = cn, _dp(data), 1, -1
    err = L.Error_t()
    _check(L.lib().dyn_motion_write(_b(path), C.byref(mot), step, C.byref(err)), err)


def read_ktx(path, segments=None):
    """Read a kinetics file (.ktx) into a table, file units. segments: the model's segment
    names (a Model or a list), so that `<seg>_force` (6 numbers) and `<seg>_torque` (3) are
    recognised; their columns are named `<element>.0` ... `<element>.5`."""
    if isinstance(segments, Model):
        segments = [s.name for s in segments.segments]
    segs = segments or []
    sn = (C.c_char_p * max(len(segs), 1))(*[s.encode() for s in segs])
    lib, k, err = L.lib(), L.Ktx(), L.Error_t()
    _check(lib.dyn_ktx_read(_b(path), sn if segs else None, len(segs), C.byref(k),
                            C.byref(err)), err)
    try:
        n, c = k.nframes, k.ncol
        data = np.ctypeslib.as_array(k.data, shape=(n, c)).copy() if n * c else np.zeros((n, c))
        names = []
        for i in range(k.nelements):
            nm, w = _s(k.names[i]), k.width[i]
            names += [nm] if w == 1 else ["%s.%d" % (nm, j) for j in range(w)]
        return _table([data[:, i] for i in range(c)], names)
    finally:
        lib.dyn_ktx_free(C.byref(k))


def write_ktx(path, table, otherdata=0, enforce_constraints=True):
    """Write a table as a kinetics file: columns `<element>.0 ...` (as read_ktx names them) are
    one element of that width, every other column an element of width 1."""
    names, data = _columns(table)
    elems, widths = [], []
    for n in names:
        base, _, j = n.rpartition(".")
        if base and j.isdigit():
            if j == "0":
                elems.append(base)
                widths.append(1)
            else:
                widths[-1] += 1
        else:
            elems.append(n)
            widths.append(1)
    k = L.Ktx()
    k.nframes, k.nelements, k.otherdata = data.shape[0], len(elems), otherdata
    k.enforce_constraints = int(bool(enforce_constraints))
    k.names = (C.c_char_p * len(elems))(*[e.encode() for e in elems])
    k.width = (C.c_int * len(elems))(*widths)
    k.ncol, k.data = data.shape[1], _dp(data)
    err = L.Error_t()
    _check(L.lib().dyn_ktx_write(_b(path), C.byref(k), C.byref(err)), err)


# ---- whole runs ------------------------------------------------------------------------------
class RunResult(_Rec):
    """inverse (bool), motion (table, file units), output_motion, output_kinetics (paths
    written or ""), nrow, rhs_evaluations, wall_s, warnings (every input file warning of the
    run as "file:line: text", the lines `dynsim run` prints)."""


def _run_result(r):
    return RunResult(inverse=bool(r.inverse), nrow=r.nrow, motion=_motion_table(r.motion),
                     output_motion=_s(r.output_motion), output_kinetics=_s(r.output_kinetics),
                     rhs_evaluations=r.rhs_evaluations, wall_s=r.wall_s,
                     warnings=_warnings(r.warning_list, r.nwarning))


def _warnings(ptr, n):
    out = []
    if ptr and n > 0:
        ws = C.cast(ptr, C.POINTER(L.ReadWarning))
        for i in range(n):
            w = ws[i]
            f, t = _s(w.file), _s(w.text)
            out.append("%s:%d: %s" % (f, w.line, t) if w.line else ("%s: %s" % (f, t) if f else t))
    return out


def run_params(params, output_dir=None, model_jnt=None, muscle_file=None, integrator=None,
               tolerance=None, lowpass=None, torque_file=None, no_muscles=False,
               muscle_law=None, excitation=None, strict=False):
    """Run a params file exactly as `dynsim run` does (the same library call, the same files
    written). Keyword arguments are the dyn_run_def fields (dynsim_tools.h); integrator and
    muscle_law also take names ("rk_merson", "thelen2003"); excitation is a callable e(t);
    strict=True makes every input file warning an Error (`dynsim run --strict`).
    Returns a RunResult."""
    lib = L.lib()
    d = lib.dyn_run_def_default()
    d.model_jnt, d.muscle_file, d.output_dir = _b(model_jnt), _b(muscle_file), _b(output_dir)
    d.torque_file = _b(torque_file)
    if integrator is not None:
        d.integrator = _integrator(lib, integrator)
    if tolerance is not None:
        d.tolerance = tolerance
    if lowpass is not None:
        d.lowpass = int(lowpass)
    d.no_muscles = int(bool(no_muscles))
    d.strict = int(bool(strict))
    if muscle_law is not None:
        d.muscle_law = (lib.dyn_muscle_law_from_name(muscle_law.encode())
                        if isinstance(muscle_law, str) else int(muscle_law))
        if d.muscle_law < 0:
            raise ValueError("unknown muscle law %r" % muscle_law)
    keep = {}
    if excitation is not None:
        d.excitation = _excitation_cb(excitation, keep)
    r, err = L.RunResult(), L.Error_t()
    st = lib.dyn_run_params(_b(params), C.byref(d), C.byref(r), C.byref(err))
    try:
        if st != 0:
            if "exc" in keep:
                raise keep["exc"]
            _raise(err, st)
        return _run_result(r)
    finally:
        lib.dyn_run_result_free(C.byref(r))


__all__ = ["Status", "Error", "Model", "Sim", "GenCoord", "Segment", "Joint", "Muscle",
           "Excitation", "read_mot", "write_mot", "read_ktx", "write_ktx", "run_params",
           "RunResult", "pulses_to_excitation", "version"]
