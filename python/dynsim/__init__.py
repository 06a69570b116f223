"""dynsim from Python: a ctypes binding of libdynsim's public C API (c_api/*.h).

    import dynsim
    with dynsim.Model("models/kick/kick.jnt", "data/kick_nominal.msl") as m:
        lmt, r = m.geometry([0.0, 1.0])          # m, and moment arms (nmuscle x nq)

Model (gencoords, segments, joints, muscles; geometry, inverse_dynamics, reactions, energy,
mass_centers, is_planar, muscle_wraps, excitation), Sim (forward simulation: step, run),
run_params (a whole params run, as `dynsim run`), read_mot / write_mot / read_ktx / write_ktx,
Evaluator and optimize (the excitation search), Error (with .file, .line, .code, .message).
SI units in arrays, file units (degrees) in tables read from or written to files. The library
is found through $DYNSIM_LIB, the pkg-config file dynsim.pc, the build tree of a source
checkout, or the system search path (dynsim._lib.find_library).
"""
from ._core import (Error, Excitation, GenCoord, Joint, Model, Muscle, RunResult, Segment,
                    Sim, Status, pulses_to_excitation, read_ktx, read_mot, run_params, version,
                    write_ktx, write_mot)
from ._lib import find_library
from ._optimize import Evaluator, optimize

__version__ = "0.1.0"
__all__ = ["Error", "Status", "Model", "Sim", "GenCoord", "Segment", "Joint", "Muscle",
           "RunResult", "Excitation", "run_params", "read_mot", "write_mot", "read_ktx",
           "write_ktx", "Evaluator", "optimize", "pulses_to_excitation", "version", "find_library"]
