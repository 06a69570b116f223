"""The excitation optimizer (dynsim_optimize.h), wrapped thinly: Evaluator is the objective for
the user's own optimizer, optimize() is `dynsim optimize`. Option names are the C field names
of dyn_optimize_def; any field the header has is accepted, so new fields need no code here."""
import ctypes as C
import os

import numpy as np

from . import _lib as L
from ._core import _b, _check, _Closing, _dp, _raise, _run_result, _s, Error

_EVAL_FIELDS = [f for f, _ in L.OptEval._fields_]


def _eval_dict(ev, rms_coord=None):
    out = {f: getattr(ev, f) for f in _EVAL_FIELDS}
    if rms_coord is not None:
        out["rms_coord_deg"] = np.array(rms_coord)
    out["failed"] = bool(ev.failed)
    return out


def _opt_def(lib, opts, keep):
    d = lib.dyn_optimize_def_default()
    for key, v in opts.items():
        if key in ("muscles", "coords"):
            if v is None:
                continue
            arr = (C.c_char_p * len(v))(*[s.encode() for s in v])
            keep[key] = arr
            setattr(d, key, arr)
            setattr(d, "nmuscle" if key == "muscles" else "ncoord", len(v))
        elif key == "progress":
            def cb(p, _user, fn=v):
                try:
                    q = p.contents
                    return int(bool(fn({f: getattr(q, f) for f, _ in L.OptProgress._fields_})))
                except BaseException as exc:
                    keep["exc"] = exc
                    return 1
            keep["progress"] = L.PROGRESS_FN(cb)
            d.progress = keep["progress"]
        elif key == "local" and isinstance(v, str):
            d.local = {"bobyqa": 0, "sbplx": 1, "none": 2}[v.lower()]
        elif key == "method" and isinstance(v, str):
            d.method = {"cmaes": 0, "sampling": 1}[v.lower()]
        elif key in ("internal_magic", "user_data", "nmuscle", "ncoord") or \
                key not in dict(L.OptDef._fields_):
            raise TypeError("unknown optimizer option %r" % key)
        else:
            setattr(d, key, v)
    return d


class Evaluator(_Closing):
    """The objective of the excitation search, for any optimizer (scipy.optimize, CMA-ES).

    Evaluator("params_forward.txt", "kick.mot", muscles=[...], **options) prepares it;
    ev(x) returns the objective (deg) at x = (onset_s, offset_s, level) per muscle, any finite
    x accepted; ev.evaluate(x, final=False) returns every number of the evaluation. Thread-
    safe: calls from several threads run concurrently (the library call releases the GIL)."""

    def __init__(self, params, target, **options):
        self._lib, self._keep = L.lib(), {}
        d = _opt_def(self._lib, options, self._keep)
        err = L.Error_t()
        h = self._lib.dyn_optimizer_create(_b(params), _b(target), C.byref(d), C.byref(err))
        if not h:
            _raise(err)
        self._h = h
        lib = self._lib
        self.nx = lib.dyn_optimizer_nx(h)
        self.muscles = []   # 3 numbers (pulse) or `nodes` values per muscle: count the names
        while lib.dyn_optimizer_muscle_name(h, len(self.muscles)):
            self.muscles.append(_s(lib.dyn_optimizer_muscle_name(h, len(self.muscles))))
        self.coords = [_s(lib.dyn_optimizer_coord_name(h, i))
                       for i in range(lib.dyn_optimizer_ncoord(h))]
        t0, t1 = C.c_double(), C.c_double()
        lib.dyn_optimizer_get_span(h, C.byref(t0), C.byref(t1))
        self.span = (t0.value, t1.value)
        self.x0 = np.zeros(self.nx)
        lib.dyn_optimizer_get_initial_x(h, _dp(self.x0), self.nx)

    @property
    def handle(self):
        if not getattr(self, "_h", None):
            raise ValueError("evaluator is closed")
        return self._h

    def close(self):
        if getattr(self, "_h", None):
            self._lib.dyn_optimizer_destroy(self._h)
            self._h = None

    def evaluate(self, x, final=False):
        """Dict of dyn_optimize_eval's fields (objective, rms_deg, rms_coord_deg, peak_deg,
        peak_time_s, peak_coord, rms_vel_deg_s, effort, failed, t_reached_s); final=True uses
        the params' tolerance instead of the search tolerance."""
        x = np.ascontiguousarray(x, dtype=np.float64).reshape(-1)
        ev, err = L.OptEval(), L.Error_t()
        rc = np.zeros(len(self.coords))
        _check(self._lib.dyn_optimizer_evaluate(self.handle, _dp(x), x.shape[0], int(final),
                                                C.byref(ev), _dp(rc), rc.shape[0],
                                                C.byref(err)), err)
        return _eval_dict(ev, rc)

    def __call__(self, x):
        return self.evaluate(x)["objective"]

    def run(self, **options):
        """dyn_optimizer_run with these run options (threads, seed, max_evals, ...; default:
        those given at construction). Returns a dict: x, best, best_search and the counts."""
        keep = {}
        d = _opt_def(self._lib, options, keep) if options else None
        r, err = L.OptResult(), L.Error_t()
        st = self._lib.dyn_optimizer_run(self.handle, C.byref(d) if d else None, C.byref(r),
                                         C.byref(err))
        try:
            if st != 0:
                if "exc" in keep or "exc" in self._keep:
                    raise keep.get("exc") or self._keep.pop("exc")
                _raise(err, st)
            # the result's arrays (allocated by the run): x, static_x (nx), rms_coord_deg
            # (ncoord); copied out before dyn_optimize_result_free
            sizes = {"x": r.nx, "static_x": r.nx, "rms_coord_deg": r.ncoord}
            out = {}
            for f, _ in L.OptResult._fields_:   # whatever fields this library's result has
                v = getattr(r, f)
                if isinstance(v, L.OptEval):
                    v = _eval_dict(v)
                elif f in sizes:
                    v = np.array(v[:sizes[f]]) if v else np.zeros(sizes[f])
                out[f] = v
            out["best"]["rms_coord_deg"] = out["rms_coord_deg"]
            return out
        finally:
            self._lib.dyn_optimize_result_free(C.byref(r))

    def save(self, x, msl, mot, params_copy):
        """dyn_optimizer_save: write the muscle file, the params copy and the motion of x;
        returns the run's RunResult."""
        x = np.ascontiguousarray(x, dtype=np.float64).reshape(-1)
        run, err = L.RunResult(), L.Error_t()
        st = self._lib.dyn_optimizer_save(self.handle, _dp(x), x.shape[0], _b(msl), _b(mot),
                                          _b(params_copy), C.byref(run), C.byref(err))
        try:
            _check(st, err)
            return _run_result(run)
        finally:
            self._lib.dyn_run_result_free(C.byref(run))


def optimize(params, target, out_msl=None, **options):
    """`dynsim optimize PARAMS --target TARGET [-o OUT.msl]`: search, then write OUT.msl
    (default optimized.msl next to params), optimized.mot and optimized_params.txt next to it.
    Options are dyn_optimize_def fields (muscles, coords, threads, seed, max_evals, stages,
    starts, weight_vel, effort, tolerance, progress=callable(dict) -> stop?, ...). Returns the
    Evaluator.run dict plus "run" (the RunResult of the written motion) and the paths."""
    if out_msl is None:
        out_msl = os.path.join(os.path.dirname(os.path.abspath(params)), "optimized.msl")
    d = os.path.dirname(os.path.abspath(out_msl))
    mot, copy = os.path.join(d, "optimized.mot"), os.path.join(d, "optimized_params.txt")
    with Evaluator(params, target, **options) as ev:
        err = L.Error_t()
        _check(ev._lib.dyn_optimizer_check_outputs(ev.handle, _b(out_msl), _b(mot), _b(copy),
                                                   C.byref(err)), err)
        res = ev.run()
        res["run"] = ev.save(res["x"], out_msl, mot, copy)
        res.update(muscles=ev.muscles, msl=out_msl, mot=mot, params_copy=copy)
        return res


__all__ = ["Evaluator", "optimize", "Error"]
