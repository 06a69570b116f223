/* dynsim_optimize.h -- find muscle excitations that make a forward simulation reproduce a
 * target motion (`dynsim optimize`), and the objective on its own for lab code that drives its
 * own optimizer (the lab's Matlab route). C99; uses dynsim.h and dynsim_io.h.
 *
 * What is optimized: one rectangular excitation pulse per chosen muscle (muscle model 8,
 * docs/formats.md#onset-offset-and-level: e = level for onset <= t < offset, else 0), three numbers
 * per muscle. Muscles not chosen keep the excitation of the muscle file. With def.nodes = N
 * (`--excitation nodes:N`) each chosen muscle's excitation is instead N piecewise-linear nodes
 * equally spaced over the span (N numbers per muscle, see dyn_optimize_def.nodes); everything
 * below that says "pulse" then reads "nodes" (x = node values, E = integral of e^2 over the
 * span / T). Several pulses per muscle are not supported.
 *
 * The simulation is the forward run of a params file (docs/formats.md#params-file): model =
 * joint_file + muscle_file, initial state from the `<gencoord> <deg> <deg/s>` lines (and `<muscle>
 * <a> [<lm>]` lines), start_time, the `equilibrium` rule, the internal step capped at step_size,
 * the integrator stopped at every pulse edge and excitation jump, as `dynsim run` does. It
 * runs from start_time to the last target time and is compared at the target's rows.
 *
 * Objective (deg): f = rms_q + weight_vel * rms_u + effort * E, where
 *   rms_q = sqrt(mean over compared rows and coordinates of (q_sim - q_target)^2), degrees,
 *   rms_u = the same for velocities, deg/s (target velocities from `<q>_vel` columns if the
 *           target has them, else central differences of the target angles),
 *   E     = sum over optimized muscles of level^2 (offset - onset) / (t_end - t_start),
 *           dimensionless (0 .. nmuscle).
 * A simulation that fails (integrator failure, range violation) scores failure_penalty_deg
 * times (2 - fraction of the time span reached): large and finite, never an error.
 *
 * The search (dyn_optimizer_run, default method DYN_OPT_METHOD_CMAES), in order:
 *  1. First guess from the motion itself (dyn_optimizer_static, no simulation): the
 *     inverse-dynamics torques of the target; per target row, min sum a^2 subject to
 *     sum r F(a) = torque on the compared coordinates, 0 <= a <= 1 (NLopt SLSQP; each muscle's
 *     own force-length-velocity curves along the target kinematics, tendon in static
 *     equilibrium with the fibre, rigid-tendon fibre speed); rows the muscles cannot make keep
 *     their least-squares activations and report a torque residual; then the activation
 *     dynamics inverted to excitations, and one pulse per muscle fitted to the activations.
 *  2. A Levenberg-Marquardt polish of that guess on the angle residuals (finite-difference
 *     Jacobian on all threads, at polish_tolerance; a variable on a bound of its range whose
 *     descent points outward is held there). Often enough on its own. If the polished objective
 *     is above done_deg: horizon continuation from the guess, the polish on the rows up to 1/2
 *     of the span and then on all of them, and if still above, in thirds (each early stage
 *     stops at done_deg). An early pulse's error grows through the rest of the motion, so over
 *     the whole span the late rows dominate and a polish can trade early pulses for late ones;
 *     fitting the early motion first pins them.
 *  3. While the polished objective is above done_deg and budget is left: a CMA-ES run (pagmo's
 *     cmaes; every generation's offspring simulated on all threads, each into its own slot)
 *     from the guess, IPOP restarts with twice the population and a wider step each time; a
 *     run hands over to another LM polish once a point scores below handover_deg, converges,
 *     or spends its share.
 *  4. The best point re-evaluated at the search and at the params' tolerance.
 * Budget: max_evals simulations over all phases (each polish at most polish_evals of them,
 * a continuation in k stages k polish_evals, both continuations together max_evals / 2);
 * time_limit_s stops it early with the best so far. For one seed the result is bit-identical
 * for any thread count. DYN_OPT_METHOD_SAMPLING keeps the first session's search
 * (Latin-hypercube sampling and NLopt local runs in horizon stages, then the polish).
 *
 * Thread safety: a dyn_optimizer is immutable after dyn_optimizer_create; dyn_optimizer_evaluate
 * may be called from any number of threads at once on one optimizer (each call builds its own
 * dyn_sim). dyn_optimizer_run is one call at a time per optimizer; it runs its own threads.
 */
#ifndef DYNSIM_OPTIMIZE_H
#define DYNSIM_OPTIMIZE_H

#include "dynsim.h"
#include "dynsim_io.h"

struct dyn_run_result; /* dynsim_tools.h */

#ifdef __cplusplus
extern "C" {
#endif

/* Progress report passed to the progress callback of dyn_optimizer_run. */
typedef struct dyn_optimize_progress {
  int phase;              /* 1 = global (CMA-ES or sampling), 2 = local (LM polish, or NLopt
                             runs of the sampling method), 3 = final run */
  int stage, nstage;      /* SAMPLING: horizon stage (1 .. nstage). CMAES: nstage = 0 (no
                             horizon stages) and stage = the CMA-ES runs started so far (0
                             during the guess and its polish, r during run r and its polish) */
  double horizon_s;       /* end of this stage's horizon (CMAES: the span's end), s; best_*
                             refer to it */
  long evaluations;       /* objective evaluations so far */
  long max_evaluations;   /* the budget (max_evals) */
  long failures;          /* failed simulations so far */
  double best_objective;  /* best objective so far, deg (HUGE_VAL before the first) */
  double best_rms_deg;    /* combined RMS of that point, deg */
  double elapsed_s;       /* wall time since the start of dyn_optimizer_run, s */
} dyn_optimize_progress;

/* Progress callback: called from the thread that called dyn_optimizer_run (never from a
 * worker), about every progress_interval_s and once at the end of each phase. Return 0 to go
 * on; any other value stops the run with DYN_ERR_CALLBACK. */
typedef int (*dyn_optimize_progress_fn)(const dyn_optimize_progress *p, void *user_data);

typedef enum dyn_optimize_local {
  DYN_OPT_LOCAL_BOBYQA = 0, /* NLopt LN_BOBYQA (quadratic models, bound constraints) */
  DYN_OPT_LOCAL_SBPLX = 1,  /* NLopt LN_SBPLX (Subplex: Nelder-Mead on subspaces), default:
                               more robust on the kick's rugged objective (knee restraint
                               contact) than BOBYQA in our trials */
  DYN_OPT_LOCAL_NONE = 2    /* global sampling only */
} dyn_optimize_local;

typedef enum dyn_optimize_method {
  DYN_OPT_METHOD_CMAES = 0,   /* default: static-optimization guess, IPOP-CMA-ES, LM polish
                                 (dyn_optimizer_run) */
  DYN_OPT_METHOD_SAMPLING = 1 /* the first session's search: Latin-hypercube sampling and NLopt
                                 local runs in horizon stages, then the LM polish */
} dyn_optimize_method;

/* Options; initialise with dyn_optimize_def_default() and override what you need. */
typedef struct dyn_optimize_def {
  const char *const *muscles;  /* Nullable (nmuscle): names of the optimized muscles; NULL =
                                  rect_fem, glut_max2, med_gas (the lab's three) */
  int nmuscle;                 /* >= 1 when muscles is given (any number: sizes come from the
                                  model and the request); -1 with muscles NULL = every muscle
                                  of the model */
  const char *const *coords;   /* Nullable (ncoord): compared gencoords (target columns of the
                                  same names); NULL = hip_flexion, knee_flexion */
  int ncoord;                  /* >= 1 when coords is given */
  double weight_vel;           /* weight of rms_u, deg per deg/s; default 0 */
  double effort;               /* weight of E, deg; default 0 */
  double failure_penalty_deg;  /* objective scale of a failed simulation, default 1e4 deg */
  int integrator;              /* -1 = params/default (cvode); else a dyn_integrator */
  double tolerance;            /* integrator accuracy during the search, dimensionless;
                                  default 1e-7: the coarsest accuracy at which the objective is
                                  smooth in the pulse times (monotone, second differences below
                                  1e-4 deg over 0.01 ms steps; at 1e-5 it is jagged at 2e-2 deg,
                                  docs/muscle-laws.md); <= 0 = the params' tolerance. Final
                                  numbers always use the params' tolerance. */
  /* dyn_optimizer_run only */
  int threads;                 /* worker threads; 0 = all online cores (default) */
  unsigned long seed;          /* seed of CMA-ES (or of the global sample); default 1 */
  long max_evals;              /* evaluation budget of the search (simulations), default 2000 */
  double global_fraction;      /* SAMPLING only (CMAES splits its budget as dyn_optimizer_run
                                  says): 60 % of max_evals is the staged search, 40 % the LM
                                  polish, and global_fraction is the share of that 60 % spent
                                  on Latin-hypercube sampling; default 0.3 */
  int starts;                  /* SAMPLING: local runs (multi-start from the best distinct global
                                  points) per stage, default 2. Must not depend on threads: the result
                                  depends on it. */
  int stages;                  /* SAMPLING: horizon stages of the local phase, default 3 (see
                                  dyn_optimizer_run); 1 = fit the whole span at once */
  dyn_optimize_local local;    /* SAMPLING: local method, default SBPLX */
  double local_step;           /* SAMPLING: initial local step, fraction of each variable's range,
                                  default 0.1 */
  double ftol_abs_deg;         /* SAMPLING: local stop: objective change below this, deg; default 1e-4 */
  dyn_optimize_progress_fn progress; /* Nullable */
  void *user_data;             /* passed to progress */
  double progress_interval_s;  /* default 0.25 s */
  dyn_optimize_method method;  /* default DYN_OPT_METHOD_CMAES */
  int use_static;              /* CMAES: 1 (default) = start from the static-optimization guess
                                  (dyn_optimizer_static); 0 = from the muscle file's pulses */
  double sigma0;               /* CMAES: initial step of the first CMA-ES run, fraction of each
                                  variable's range, default 0.15 (restarts widen it) */
  double polish_tolerance;     /* integrator accuracy of the LM polish, default 1e-7 (as the
                                  search): at a coarser one such as 1e-5 the objective is jagged
                                  in the pulse times (CVODE's step and order choices change
                                  discontinuously with them, even with the edge stops;
                                  docs/muscle-laws.md), which a finite-difference Jacobian reads
                                  as slope; <= 0 = params' */
  double handover_deg;         /* CMAES: a CMA-ES run hands over to the LM polish once a point
                                  scores below this, deg; default 0.3 */
  double done_deg;             /* CMAES: stop searching once the polished objective is below
                                  this, deg; default 0.01 */
  long polish_evals;           /* CMAES: evaluations of one LM polish, 0 (default) =
                                  30 (nx + 2), about 30 iterations */
  double time_limit_s;         /* wall-time limit of dyn_optimizer_run, s; 0 = none (default).
                                  Checked between CMA-ES generations and LM iterations; the best
                                  point so far is returned (result.time_limited = 1). */
  int nodes;                   /* excitation of each optimized muscle: 0 (default) = one pulse
                                  (onset_s, offset_s, level); N >= 2 = N nodes, the values
                                  e_0 .. e_{N-1} in [0, 1] at t_k = t0 + k T / (N - 1) over the
                                  span [t0, t1] (T = t1 - t0), e linear between nodes (`--excitation
                                  nodes:N`), any N >= 2 (sizes follow the request; nodes finer
                                  than the target's rows are not determined by the motion);
                                  method CMAES only. */
  int internal_magic;
} dyn_optimize_def;

/* The defaults listed in the field comments. */
DYN_API dyn_optimize_def dyn_optimize_def_default(void);

/* Everything one evaluation tells (plain data; the per-coordinate RMS goes to a caller buffer
 * of dyn_optimizer_evaluate, and to dyn_optimize_result.rms_coord_deg for the best point). */
typedef struct dyn_optimize_eval {
  double objective;                          /* f above, deg */
  double rms_deg;                            /* rms_q over all compared coordinates, deg */
  double peak_deg;                           /* largest |q_sim - q_target|, deg */
  double peak_time_s;                        /* time of that error, s */
  int peak_coord;                            /* index of its coordinate */
  double rms_vel_deg_s;                      /* rms_u, deg/s */
  double effort;                             /* E, dimensionless */
  int failed;                                /* 1 if the simulation failed (then objective =
                                                the penalty and the other fields cover the
                                                rows reached) */
  double t_reached_s;                        /* last time simulated, s */
} dyn_optimize_eval;

typedef struct dyn_optimizer dyn_optimizer;

/* CONSTRUCTOR. Prepare the objective: read the params file (a forward run: no kinetics file
 * that prescribes the motion), load its model, read the target motion (needs a `time` column
 * and one column per compared gencoord, docs/formats.md#motion-file; rows before start_time are
 * ignored) and check the muscle names. Nullable: def (defaults), err. Returns NULL on failure with
 * err filled (file, line, message). Destroy with dyn_optimizer_destroy. */
DYN_API dyn_optimizer *dyn_optimizer_create(const char *params_path, const char *target_mot,
                                            const dyn_optimize_def *def, dyn_error *err);
/* DESTRUCTOR. NULL is a no-op. */
DYN_API void dyn_optimizer_destroy(dyn_optimizer *o);

/* METHOD. Number of design variables: 3 (pulse) or def.nodes per optimized muscle. */
DYN_API int dyn_optimizer_nx(const dyn_optimizer *o);
/* METHOD. Name of optimized muscle i (owned by the optimizer), NULL if out of range. */
DYN_API const char *dyn_optimizer_muscle_name(const dyn_optimizer *o, int i);
/* METHOD. Number and names of the compared coordinates. */
DYN_API int dyn_optimizer_ncoord(const dyn_optimizer *o);
DYN_API const char *dyn_optimizer_coord_name(const dyn_optimizer *o, int i);
/* METHOD. Time span of the comparison [t_start, t_end], s (params start_time .. last target
 * row): the bounds of onset and offset. */
DYN_API void dyn_optimizer_get_span(const dyn_optimizer *o, double *t_start_s, double *t_end_s);
/* METHOD. The pulses the muscle file gives the optimized muscles, as x (nx): (onset_s,
 * offset_s, level) per muscle; zeros for a muscle without a pulse. */
DYN_API dyn_status dyn_optimizer_get_initial_x(const dyn_optimizer *o, double *x, int nx);

/* METHOD. Evaluate the objective at x (nx): (onset_s, offset_s, level) per optimized muscle,
 * in the order of dyn_optimizer_muscle_name. Any finite x is accepted: onset and offset are
 * clipped to the span, level to [0, 1], and offset <= onset means no pulse (e = 0), so an
 * unconstrained optimizer (fminsearch) can drive it. A failed simulation is not an error:
 * out->failed = 1 and out->objective = the penalty. rms_coord_deg (Nullable, ncoord =
 * dyn_optimizer_ncoord): the RMS of each compared coordinate, deg, in the order of
 * dyn_optimizer_coord_name. Returns DYN_ERR_BAD_ARG (nx or ncoord wrong, x not finite, NULL
 * pointers) or DYN_ERR_NOMEM with err (Nullable) filled. Thread-safe.
 * accuracy_final: 0 = the search tolerance (def.tolerance), 1 = the params' tolerance. */
DYN_API dyn_status dyn_optimizer_evaluate(const dyn_optimizer *o, const double *x, int nx,
                                          int accuracy_final, dyn_optimize_eval *out,
                                          double *rms_coord_deg, int ncoord, dyn_error *err);

/* Result of dyn_optimizer_run. Its arrays are allocated by the run, sized by the request (nx,
 * ncoord): free them with dyn_optimize_result_free. */
typedef struct dyn_optimize_result {
  int nmuscle;                                   /* optimized muscles */
  int nx;                                        /* design variables (dyn_optimizer_nx) */
  int ncoord;                                    /* compared coordinates */
  double *x;                                     /* (nx) best (onset_s, offset_s, level) per
                                                    muscle, or N node values with def.nodes;
                                                    offset clipped to the span, onset <= offset */
  double *rms_coord_deg;                         /* (ncoord) RMS of each compared coordinate at
                                                    x, params' tolerance, deg */
  dyn_optimize_eval best;                        /* its evaluation at the params' tolerance */
  dyn_optimize_eval best_search;                 /* the same point at the search tolerance */
  long evaluations;                              /* objective evaluations (search + final) */
  long global_evaluations, local_evaluations;
  long failures;                                 /* failed simulations among them */
  int threads;                                   /* worker threads used */
  int starts;                                    /* local runs done */
  int best_start;                                /* local run that gave the best point, -1 =
                                                    a global sample */
  double wall_s;                                 /* wall time of dyn_optimizer_run, s */
  /* CMAES method only */
  int has_static;                                /* 1 if the static guess was computed */
  double *static_x;                              /* (nx) its pulses (zeros without the guess) */
  dyn_optimize_eval static_eval;                 /* its evaluation (search tolerance) */
  double static_max_residual_Nm;                 /* largest torque residual of its rows */
  int static_nfeasible, static_nframe;           /* feasible rows of the static optimization */
  int cmaes_runs;                                /* CMA-ES runs (1 + IPOP restarts) */
  long cmaes_evaluations;                        /* evaluations spent in CMA-ES */
  dyn_optimize_eval cmaes_best;                  /* best CMA-ES point (search tolerance) */
  int time_limited;                              /* 1 if time_limit_s stopped the search */
} dyn_optimize_result;

/* METHOD. Search for the best x: with method DYN_OPT_METHOD_CMAES (default) the four steps of
 * the header comment (static guess, LM polish, IPOP-CMA-ES each followed by a polish, final
 * evaluation). Variables inside the search: onset = t0 + u1 T, offset = min(onset + u2 T, t1),
 * level = u3, u in [0, 1]^3, T = t1 - t0, so onset <= offset always holds.
 * With DYN_OPT_METHOD_SAMPLING, the first session's search in `stages` horizon stages: stage s
 * fits the target rows up to s/stages of the span. Each stage: (1) global: a seeded
 * Latin-hypercube sample of global_fraction * 0.6 max_evals / stages points, evaluated in
 * parallel -- stage 1 over the whole unit cube plus the muscle file's pulses as point 0; later
 * stages keep the previous stage's results and resample only the muscles the previous horizon
 * did not test; (2) local: `starts` NLopt runs (SBPLX or BOBYQA, on f^2) from the best distinct
 * points, one per thread. Then the LM polish (40 % of max_evals) from the best point and the
 * other local results, and the final evaluation.
 * Deterministic: for one seed, the result (x and every number in best) is bit-identical for any
 * thread count (the time limit aside). Nullable: def (the create def's run fields; NULL =
 * those of create), out must not be NULL. Returns DYN_OK, DYN_ERR_CALLBACK (progress asked to
 * stop; out holds the best so far), DYN_ERR_NOMEM or DYN_ERR_INTERNAL (thread, NLopt or pagmo
 * failure) with err filled. out is overwritten (free a previous result first); free it with
 * dyn_optimize_result_free whatever the status. */
DYN_API dyn_status dyn_optimizer_run(dyn_optimizer *o, const dyn_optimize_def *def,
                                     dyn_optimize_result *out, dyn_error *err);
/* DESTRUCTOR of the arrays of a dyn_optimize_result (zeroes it); NULL is a no-op. */
DYN_API void dyn_optimize_result_free(dyn_optimize_result *r);

/* METHOD. Write the outputs of a found x (nx, as dyn_optimizer_evaluate; clipped into the
 * span first): (1) msl_path, the params' muscle file with the optimized muscles' pulses set
 * (dynamic parameters onset/offset/level, docs/formats.md#onset-offset-and-level; declared if the
 * file lacks them; model 4 muscles become model 8, the same equations with the pulse), (2)
 * params_copy_path, a copy of the params file naming that muscle file with absolute paths,
 * output_motion_file mot_path and the outputs gencoord values, activations, forces,
 * `<muscle>_torque_<q>` (r F, N m) and `<q>_musc_torque`, (3) mot_path, by running that copy with
 * dyn_run_params. Refuses (DYN_ERR_BAD_ARG, nothing written) when an output resolves to one of the
 * inputs (params, joint, muscle or target file) or two outputs are the same path. Nullable: run
 * (else the run result, free with dyn_run_result_free), err. */
DYN_API dyn_status dyn_optimizer_save(const dyn_optimizer *o, const double *x, int nx,
                                      const char *msl_path, const char *mot_path,
                                      const char *params_copy_path, struct dyn_run_result *run,
                                      dyn_error *err);

/* METHOD. The check dyn_optimizer_save does first, on its own (call it before a long run):
 * DYN_ERR_BAD_ARG if an output path resolves to an input file or two outputs are equal. */
DYN_API dyn_status dyn_optimizer_check_outputs(const dyn_optimizer *o, const char *msl_path,
                                               const char *mot_path, const char *params_copy_path,
                                               dyn_error *err);

/* METHOD. Inverse-dynamics joint torques of the TARGET motion at times t_s (nt): tau
 * (nt x nq, N m; model coordinate order, with gravity and restraints, muscles off) that the
 * muscles would have to supply to move the leg exactly as the target does. q, u, udot come from
 * natural cubic splines through the target angles (coordinates not compared stay at their
 * initial value). For the lab's question of how r F of each muscle adds up to these moments.
 * Thread-safe. */
DYN_API dyn_status dyn_optimizer_calc_target_torques(const dyn_optimizer *o, const double *t_s,
                                                     int nt, double *tau, int nq, dyn_error *err);

/* Result of dyn_optimizer_static (free with dyn_optimize_static_free). Rows are the target's
 * rows (t >= start_time); muscles the optimized ones; coordinates the compared ones. */
typedef struct dyn_optimize_static {
  int nframe, nmuscle, ncoord;
  double *t_s;          /* (nframe) s */
  double *activation;   /* (nframe x nmuscle) static-optimization activations, 0 .. 1 */
  double *excitation;   /* (nframe x nmuscle) excitations from the inverted activation
                           dynamics, 0 .. 1 */
  double *tau_Nm;       /* (nframe x ncoord) inverse-dynamics torque of the target, N m */
  double *other_Nm;     /* (nframe x ncoord) sum r F of the muscles NOT optimized (their
                           muscle-file excitation taken as activation), N m */
  double *musc_Nm;      /* (nframe x ncoord) sum r F of the optimized muscles at activation */
  double *residual_Nm;  /* (nframe x ncoord) tau - other - musc: what the muscles cannot make */
  int *feasible;        /* (nframe) 1 if the row's torques were reached (|residual| <=
                           1e-4 (1 + |tau|) before the effort solve, 1e-6 after) */
  int nfeasible;        /* rows with feasible = 1 */
  double max_residual_Nm; /* largest |residual| */
  int nx;               /* design variables (dyn_optimizer_nx) */
  double *x;            /* (nx = 3 nmuscle) one pulse per muscle fitted to the activations
                           (onset_s, offset_s, level); with nodes (nx = N nmuscle) the node
                           values */
} dyn_optimize_static;

/* METHOD. Static optimization along the target (the search's first guess): at every target row
 * the activations a (0 .. 1) of the optimized muscles that minimize sum a^2 subject to
 * sum_i r_ci(q) F_i(a_i, q, qdot) = tau_c - other_c for each compared coordinate c, tau from
 * the inverse dynamics of the target (dyn_optimizer_calc_target_torques's splines) and F_i from
 * the muscle's own law and parameters as the simulation resolves them (model 4 curves, or Thelen
 * 2003 constants) along the target kinematics, the tendon in static equilibrium with the fibre
 * and the rigid-tendon fibre speed. Solved per row with NLopt SLSQP; a row the muscles cannot
 * make keeps its least-squares activations and reports its residual. Then excitations by
 * inverting the activation dynamics (central differences of a), and one least-squares pulse per
 * muscle fitted to the activations (with def.nodes: x holds the N node values per muscle of the
 * least-squares piecewise-linear curve through the excitations). No forward
 * simulation is run (evaluate out->x with dyn_optimizer_evaluate for its RMS). Thread-safe. Returns DYN_OK, DYN_ERR_NOMEM, or a model/muscle-file error. */
DYN_API dyn_status dyn_optimizer_static(const dyn_optimizer *o, dyn_optimize_static *out, dyn_error *err);
/* DESTRUCTOR of the arrays of a dyn_optimize_static (zeroes it); NULL is a no-op. */
DYN_API void dyn_optimize_static_free(dyn_optimize_static *s);

/* METHOD. The model the optimizer simulates (owned by it; names, sizes) and its nq. */
DYN_API const dyn_model *dyn_optimizer_model(const dyn_optimizer *o);
DYN_API int dyn_optimizer_nq(const dyn_optimizer *o);

#ifdef __cplusplus
}
#endif

#endif /* DYNSIM_OPTIMIZE_H */
