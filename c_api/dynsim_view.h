/* dynsim_view.h -- live playback of a motion in the Simbody visualizer (optional, needs a
 * display). Not included by dynsim.h: only programs that want a window include it. */
#ifndef DYNSIM_VIEW_H
#define DYNSIM_VIEW_H

#include "dynsim.h"

#ifdef __cplusplus
extern "C" {
#endif

/* METHOD. Play nframe poses q (nframe x nq, SI) of model m at the times t_s (nframe, s,
 * increasing) in a Simbody visualizer window, in real time divided by `slowdown` (> 0; 1 =
 * real time), `loops` times (>= 1): bone lines from each segment origin to its child joints,
 * joint spheres, and each muscle as a line through its path points, coloured blue (0) .. red
 * (1) by muscle_value (nframe x nmuscle, 0..1; Nullable: one neutral colour).
 * The visualizer is a separate program: on Debian set SIMBODY_VISUALIZER_NAME=simbody-visualizer
 * before the call (Simbody otherwise looks for simbody-visualizer_d; this function does not
 * touch the environment). It needs an X display: without DISPLAY the call returns
 * DYN_ERR_UNSUPPORTED at once, and no Visualizer is constructed (docs/model.md#simbody-visualizer).
 * Returns DYN_OK, DYN_ERR_BAD_ARG, DYN_ERR_UNSUPPORTED or DYN_ERR_INTERNAL (a Simbody
 * exception, e.g. the visualizer program could not be started), err (Nullable) filled. Blocks
 * until the playback ends; the window closes when it does. Not thread-safe with respect to
 * other visualizer calls. */
DYN_API dyn_status dyn_model_view_motion(const dyn_model *m, int nframe, const double *t_s,
                                         const double *q, int nq, const double *muscle_value,
                                         int nmuscle, double slowdown, int loops, dyn_error *err);

#ifdef __cplusplus
}
#endif

#endif /* DYNSIM_VIEW_H */
