"""ctypes mirror of the public C API (c_api/*.h): library loading, structs, prototypes.

Only functions declared in c_api/*.h are used. The struct layouts are checked against the C
compiler's by tests/python/test_layout.py (sizeof and offsetof of every field).
"""
import ctypes as C
import ctypes.util
import glob
import os
import shutil
import subprocess

# ---- locating libdynsim ----------------------------------------------------------------------


def _candidates_in(d):
    names = [os.path.join(d, "libdynsim.so")]
    names += sorted(glob.glob(os.path.join(d, "libdynsim.so.*")), key=len)
    return [n for n in names if os.path.isfile(n)]


def _pkg_config_libdir():
    exe = shutil.which("pkg-config")
    if not exe:
        return None
    try:
        out = subprocess.run([exe, "--variable=libdir", "dynsim"], capture_output=True,
                             text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    d = out.stdout.strip()
    return os.path.normpath(d) if out.returncode == 0 and d else None


def find_library():
    """Path of libdynsim: $DYNSIM_LIB (the .so or its directory), else the libdir of the
    pkg-config file dynsim.pc, else the build tree next to this package (build/lib of the
    source checkout), else the build/lib of the checkout `pip install ./python` was run from,
    else the system loader's search path. Raises OSError if none."""
    tried = []
    env = os.environ.get("DYNSIM_LIB")
    if env:
        if os.path.isfile(env):
            return env
        found = _candidates_in(env)
        if found:
            return found[0]
        raise OSError("DYNSIM_LIB=%s: no libdynsim.so there" % env)
    d = _pkg_config_libdir()
    if d:
        found = _candidates_in(d)
        if found:
            return found[0]
        tried.append(d + " (pkg-config dynsim)")
    here = os.path.dirname(os.path.abspath(__file__))
    build = os.path.normpath(os.path.join(here, "..", "..", "build", "lib"))
    found = _candidates_in(build)
    if found:
        return found[0]
    tried.append(build)
    try:  # written into the wheel by python/_wheel_backend.py: the checkout's build/lib
        from ._build_tree import BUILD_LIBDIR
    except ImportError:
        BUILD_LIBDIR = None
    if BUILD_LIBDIR:
        found = _candidates_in(BUILD_LIBDIR)
        if found:
            return found[0]
        tried.append(BUILD_LIBDIR)
    sys_name = ctypes.util.find_library("dynsim")
    if sys_name:
        return sys_name
    raise OSError("libdynsim not found: set DYNSIM_LIB to the library or its directory "
                  "(tried %s, and the system search path)" % ", ".join(tried))


# ---- structs (c_api/*.h) ---------------------------------------------------------------------
D3 = C.c_double * 3


class Error_t(C.Structure):
    _fields_ = [("code", C.c_int), ("file", C.c_char * 512), ("line", C.c_int),
                ("message", C.c_char * 1024)]


class QInfo(C.Structure):
    _fields_ = [("rotational", C.c_int), ("user_per_si", C.c_double),
                ("range", C.c_double * 2), ("default_value", C.c_double),
                ("locked", C.c_int), ("clamped", C.c_int), ("joint", C.c_int)]


class SegmentInfo(C.Structure):
    _fields_ = [("mass_kg", C.c_double), ("com_m", D3), ("inertia", C.c_double * 9),
                ("parent_joint", C.c_int), ("kinematic", C.c_int)]


class JointInfo(C.Structure):
    _fields_ = [("kind", C.c_int), ("parent", C.c_int), ("child", C.c_int),
                ("nmobility", C.c_int), ("first_q", C.c_int)]


class MuscleInfo(C.Structure):
    _fields_ = [(n, C.c_double) for n in (
        "max_force_N", "opt_fiber_length_m", "tendon_slack_length_m", "pennation_rad",
        "max_contraction_velocity", "timescale_s", "activation1", "activation2", "damping")] + [
        ("model", C.c_int), ("law", C.c_int), ("has_pulse", C.c_int), ("onset_s", C.c_double),
        ("offset_s", C.c_double), ("level", C.c_double), ("npoint", C.c_int),
        ("nwrap", C.c_int)]


class SegmentLoad(C.Structure):
    _fields_ = [("segment", C.c_int), ("point_m", D3), ("force_N", D3), ("torque_Nm", D3)]


class Reaction(C.Structure):
    _fields_ = [(n, D3) for n in ("contact_force_N", "contact_moment_Nm", "resultant_force_N",
                                  "gravity_part_N", "inertial_part_N", "external_part_N")]


class InverseDef(C.Structure):
    _fields_ = [("include_gravity", C.c_int), ("include_restraints", C.c_int),
                ("muscle_force_N", C.POINTER(C.c_double)), ("loads", C.POINTER(SegmentLoad)),
                ("nload", C.c_int), ("reaction_joint", C.c_int),
                ("reactions", C.POINTER(Reaction)), ("internal_magic", C.c_int)]


EXCITATION_FN = C.CFUNCTYPE(C.c_int, C.c_double, C.c_int, C.POINTER(C.c_double), C.c_void_p)
TORQUE_FN = C.CFUNCTYPE(C.c_int, C.c_double, C.c_int, C.POINTER(C.c_double),
                        C.POINTER(C.c_double), C.POINTER(C.c_double), C.c_void_p)
LOAD_FN = C.CFUNCTYPE(C.c_int, C.c_double, C.c_int, C.POINTER(SegmentLoad), C.c_void_p)


class SimDef(C.Structure):
    _fields_ = [("integrator", C.c_int), ("accuracy", C.c_double), ("max_step_s", C.c_double),
                ("muscles", C.c_int), ("excitation", EXCITATION_FN), ("torque", TORQUE_FN),
                ("load", LOAD_FN), ("nload", C.c_int), ("user_data", C.c_void_p),
                ("q0", C.POINTER(C.c_double)), ("u0", C.POINTER(C.c_double)),
                ("a0", C.POINTER(C.c_double)), ("t0_s", C.c_double),
                ("enforce_ranges", C.c_int), ("muscle_law", C.POINTER(C.c_int)),
                ("cvode_dq_jacobian", C.c_int), ("discontinuity_s", C.POINTER(C.c_double)),
                ("ndiscontinuity", C.c_int), ("equilibrium", C.c_int),
                ("internal_magic", C.c_int)]


class MuscleState(C.Structure):
    _fields_ = [(n, C.c_double) for n in ("e", "a", "lm", "vm", "lmt", "F")]


class Motion(C.Structure):
    _fields_ = [("name", C.c_char_p), ("ncol", C.c_int), ("nrow", C.c_int),
                ("colnames", C.POINTER(C.c_char_p)), ("data", C.POINTER(C.c_double)),
                ("in_degrees", C.c_int), ("has_range", C.c_int), ("range", C.c_double * 2),
                ("otherdata", C.c_int), ("calc_derivatives", C.c_double),
                ("opensim_header", C.c_int), ("line_of_first_row", C.c_int),
                ("line_of_names", C.c_int), ("warning_list", C.c_void_p), ("nwarning", C.c_int)]


class Ktx(C.Structure):
    _fields_ = [("nframes", C.c_int), ("nelements", C.c_int), ("otherdata", C.c_int),
                ("enforce_constraints", C.c_int), ("names", C.POINTER(C.c_char_p)),
                ("width", C.POINTER(C.c_int)), ("offset", C.POINTER(C.c_int)),
                ("ncol", C.c_int), ("data", C.POINTER(C.c_double)),
                ("line_of_first_row", C.c_int), ("line_of_names", C.c_int),
                ("warning_list", C.c_void_p), ("nwarning", C.c_int)]


class Function(C.Structure):
    _fields_ = [("id", C.c_int), ("kind", C.c_int), ("n", C.c_int),
                ("x", C.POINTER(C.c_double)), ("y", C.POINTER(C.c_double)),
                ("coef", C.POINTER(C.c_double)), ("cutoff_hz", C.c_double),
                ("step_zero_below", C.c_int), ("line", C.c_int)]


class ReadWarning(C.Structure):
    _fields_ = [("file", C.c_char * 512), ("line", C.c_int), ("text", C.c_char * 256)]


class RunDef(C.Structure):
    _fields_ = [("model_jnt", C.c_char_p), ("muscle_file", C.c_char_p),
                ("output_dir", C.c_char_p), ("integrator", C.c_int), ("tolerance", C.c_double),
                ("lowpass", C.c_int), ("torque_file", C.c_char_p), ("no_muscles", C.c_int),
                ("muscle_law", C.c_int), ("equilibrium", C.c_int),
                ("excitation", EXCITATION_FN),
                ("user_data", C.c_void_p), ("progress", C.c_void_p),
                ("progress_data", C.c_void_p), ("strict", C.c_int), ("warning", C.c_void_p),
                ("warning_data", C.c_void_p), ("internal_magic", C.c_int)]


class RunResult(C.Structure):
    _fields_ = [("inverse", C.c_int), ("nrow", C.c_int), ("output_motion", C.c_char * 4096),
                ("output_kinetics", C.c_char * 4096), ("rhs_evaluations", C.c_long),
                ("wall_s", C.c_double), ("motion", Motion),
                ("warning_list", C.c_void_p), ("nwarning", C.c_int)]


# ---- optimizer (dynsim_optimize.h); kept in one place so header changes stay local --------
# No fixed capacities: the result's arrays (x, static_x: nx; rms_coord_deg: ncoord) are
# allocated by the library and freed with dyn_optimize_result_free.


class OptProgress(C.Structure):
    _fields_ = [("phase", C.c_int), ("stage", C.c_int), ("nstage", C.c_int),
                ("horizon_s", C.c_double), ("evaluations", C.c_long),
                ("max_evaluations", C.c_long), ("failures", C.c_long),
                ("best_objective", C.c_double), ("best_rms_deg", C.c_double),
                ("elapsed_s", C.c_double)]


PROGRESS_FN = C.CFUNCTYPE(C.c_int, C.POINTER(OptProgress), C.c_void_p)


_OPT_DEF_FIELDS = [
    ("muscles", C.POINTER(C.c_char_p)), ("nmuscle", C.c_int), ("coords", C.POINTER(C.c_char_p)),
    ("ncoord", C.c_int), ("weight_vel", C.c_double), ("effort", C.c_double),
    ("failure_penalty_deg", C.c_double), ("integrator", C.c_int), ("tolerance", C.c_double),
    ("threads", C.c_int), ("seed", C.c_ulong), ("max_evals", C.c_long),
    ("global_fraction", C.c_double), ("starts", C.c_int), ("stages", C.c_int),
    ("local", C.c_int), ("local_step", C.c_double), ("ftol_abs_deg", C.c_double),
    ("progress", PROGRESS_FN), ("user_data", C.c_void_p), ("progress_interval_s", C.c_double)]


class OptEval(C.Structure):
    _fields_ = [("objective", C.c_double), ("rms_deg", C.c_double),
                ("peak_deg", C.c_double),
                ("peak_time_s", C.c_double), ("peak_coord", C.c_int),
                ("rms_vel_deg_s", C.c_double), ("effort", C.c_double), ("failed", C.c_int),
                ("t_reached_s", C.c_double)]


_OPT_RESULT_FIELDS = [
    ("nmuscle", C.c_int), ("nx", C.c_int), ("ncoord", C.c_int), ("x", C.POINTER(C.c_double)),
    ("rms_coord_deg", C.POINTER(C.c_double)), ("best", OptEval),
    ("best_search", OptEval), ("evaluations", C.c_long), ("global_evaluations", C.c_long),
    ("local_evaluations", C.c_long), ("failures", C.c_long), ("threads", C.c_int),
    ("starts", C.c_int), ("best_start", C.c_int), ("wall_s", C.c_double)]

# The CMA-ES search adds fields at the end of both structs (dyn_optimize_def before
# internal_magic). A library that has it exports dyn_optimizer_static; _optimizer_layout picks
# the matching layout when the library is loaded (test_layout.py checks it against the C one).
_OPT_DEF_CMAES = [("method", C.c_int), ("use_static", C.c_int), ("sigma0", C.c_double),
                  ("polish_tolerance", C.c_double), ("handover_deg", C.c_double),
                  ("done_deg", C.c_double), ("polish_evals", C.c_long),
                  ("time_limit_s", C.c_double), ("nodes", C.c_int)]
_OPT_RESULT_CMAES = [("has_static", C.c_int), ("static_x", C.POINTER(C.c_double)),
                     ("static_eval", OptEval), ("static_max_residual_Nm", C.c_double),
                     ("static_nfeasible", C.c_int), ("static_nframe", C.c_int),
                     ("cmaes_runs", C.c_int), ("cmaes_evaluations", C.c_long),
                     ("cmaes_best", OptEval), ("time_limited", C.c_int)]


def _optimizer_layout(cmaes):
    global OptDef, OptResult
    OptDef = type("OptDef", (C.Structure,), {"_fields_": _OPT_DEF_FIELDS + (
        _OPT_DEF_CMAES if cmaes else []) + [("internal_magic", C.c_int)]})
    OptResult = type("OptResult", (C.Structure,), {"_fields_": _OPT_RESULT_FIELDS + (
        _OPT_RESULT_CMAES if cmaes else [])})
    STRUCTS["dyn_optimize_def"], STRUCTS["dyn_optimize_result"] = OptDef, OptResult


STRUCTS = {"dyn_error": Error_t, "dyn_q_info": QInfo, "dyn_segment_info": SegmentInfo,
           "dyn_joint_info": JointInfo, "dyn_muscle_info": MuscleInfo,
           "dyn_segment_load": SegmentLoad, "dyn_reaction": Reaction,
           "dyn_inverse_def": InverseDef, "dyn_sim_def": SimDef,
           "dyn_muscle_state": MuscleState, "dyn_motion": Motion, "dyn_ktx": Ktx,
           "dyn_run_def": RunDef, "dyn_read_warning": ReadWarning,
           "dyn_function": Function, "dyn_run_result": RunResult,
           "dyn_optimize_progress": OptProgress, "dyn_optimize_eval": OptEval}
_optimizer_layout(False)

# ---- prototypes ------------------------------------------------------------------------------
P = C.POINTER
dp, ip, vp, cp = P(C.c_double), C.c_int, C.c_void_p, C.c_char_p
E = P(Error_t)
_PROTOS = {
    "dyn_version_string": (cp, []),
    "dyn_status_name": (cp, [ip]),
    "dyn_status_string": (cp, [ip]),
    "dyn_model_load": (vp, [cp, cp, E]),
    "dyn_model_destroy": (None, [vp]),
    "dyn_model_nq": (ip, [vp]), "dyn_model_nsegment": (ip, [vp]),
    "dyn_model_njoint": (ip, [vp]), "dyn_model_nmuscle": (ip, [vp]),
    "dyn_model_q_name": (cp, [vp, ip]), "dyn_model_segment_name": (cp, [vp, ip]),
    "dyn_model_joint_name": (cp, [vp, ip]), "dyn_model_muscle_name": (cp, [vp, ip]),
    "dyn_model_get_q_info": (ip, [vp, ip, P(QInfo)]),
    "dyn_model_get_segment_info": (ip, [vp, ip, P(SegmentInfo)]),
    "dyn_model_get_joint_info": (ip, [vp, ip, P(JointInfo)]),
    "dyn_model_get_muscle_info": (ip, [vp, ip, P(MuscleInfo)]),
    "dyn_joint_kind_name": (cp, [ip]),
    "dyn_muscle_law_name": (cp, [ip]),
    "dyn_model_get_gravity": (ip, [vp, dp]),
    "dyn_model_muscle_crosses": (ip, [vp, ip, ip]),
    "dyn_model_calc_muscle_geometry": (ip, [vp, dp, ip, dp, ip, dp, E]),
    "dyn_model_calc_segment_poses": (ip, [vp, dp, ip, dp, dp, ip, E]),
    "dyn_model_calc_energy": (ip, [vp, dp, dp, ip, dp, E]),
    "dyn_model_calc_mass_centers": (ip, [vp, dp, dp, ip, dp, dp, ip, E]),
    "dyn_model_is_planar": (ip, [vp]),
    "dyn_model_muscle_excitation": (P(Function), [vp, ip, P(C.c_int)]),
    "dyn_function_eval": (C.c_double, [P(Function), C.c_double, dp, dp]),
    "dyn_model_muscle_wrap_name": (cp, [vp, ip, ip]),
    "dyn_model_calc_muscle_wraps": (ip, [vp, dp, ip, ip, P(C.c_int), dp, ip, E]),
    "dyn_inverse_def_default": (InverseDef, []),
    "dyn_model_calc_inverse_dynamics": (ip, [vp, P(InverseDef), ip, dp, dp, dp, ip, dp, E]),
    "dyn_integrator_from_name": (ip, [cp]),
    "dyn_muscle_law_from_name": (ip, [cp]),
    "dyn_sim_def_default": (SimDef, []),
    "dyn_sim_create": (vp, [vp, P(SimDef), E]),
    "dyn_sim_destroy": (None, [vp]),
    "dyn_sim_step": (ip, [vp, C.c_double]),
    "dyn_sim_error": (E, [vp]),
    "dyn_sim_time_s": (C.c_double, [vp]),
    "dyn_sim_get_q": (ip, [vp, dp, ip]), "dyn_sim_get_u": (ip, [vp, dp, ip]),
    "dyn_sim_get_udot": (ip, [vp, dp, ip]),
    "dyn_sim_get_muscle_states": (ip, [vp, P(MuscleState), ip]),
    "dyn_sim_get_moment_arms": (ip, [vp, dp, ip, ip]),
    "dyn_sim_rhs_count": (C.c_long, [vp]),
    "dyn_sim_calc_reaction": (ip, [vp, ip, P(Reaction), dp, ip]),
    "dyn_motion_read": (ip, [cp, P(Motion), E]),
    "dyn_motion_write": (ip, [cp, P(Motion), C.c_double, E]),
    "dyn_motion_free": (None, [P(Motion)]),
    "dyn_ktx_read": (ip, [cp, P(cp), ip, P(Ktx), E]),
    "dyn_ktx_write": (ip, [cp, P(Ktx), E]),
    "dyn_ktx_free": (None, [P(Ktx)]),
    "dyn_run_def_default": (RunDef, []),
    "dyn_run_params": (ip, [cp, P(RunDef), P(RunResult), E]),
    "dyn_run_result_free": (None, [P(RunResult)]),
    "dyn_optimizer_create": (vp, [cp, cp, vp, E]),
    "dyn_optimizer_destroy": (None, [vp]),
    "dyn_optimizer_nx": (ip, [vp]),
    "dyn_optimizer_muscle_name": (cp, [vp, ip]),
    "dyn_optimizer_ncoord": (ip, [vp]),
    "dyn_optimizer_coord_name": (cp, [vp, ip]),
    "dyn_optimizer_get_span": (None, [vp, dp, dp]),
    "dyn_optimizer_get_initial_x": (ip, [vp, dp, ip]),
    "dyn_optimizer_evaluate": (ip, [vp, dp, ip, ip, P(OptEval), dp, ip, E]),
    "dyn_optimizer_run": (ip, [vp, vp, vp, E]),
    "dyn_optimize_result_free": (None, [vp]),
    "dyn_optimizer_save": (ip, [vp, dp, ip, cp, cp, cp, P(RunResult), E]),
    "dyn_optimizer_check_outputs": (ip, [vp, cp, cp, cp, E]),
}

_lib = None


def lib():
    """The loaded library, with prototypes set (loaded on first use)."""
    global _lib
    if _lib is None:
        path = find_library()
        L = C.CDLL(path)
        _optimizer_layout(hasattr(L, "dyn_optimizer_static"))
        protos = dict(_PROTOS, dyn_optimize_def_default=(OptDef, []))
        for name, (res, args) in protos.items():
            f = getattr(L, name)
            f.restype = res
            f.argtypes = args
        L.path = path
        _lib = L
    return _lib
