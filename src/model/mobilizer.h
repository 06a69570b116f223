/* mobilizer.h -- the SIMM custom mobilizer's state over the C joint chain (chain.c,
 * docs/model.md#custom-mobilizer): which model coordinate each mobility is, and X_FM, H and
 * HDot kept while the joint's coordinates (and rates) stay the same, so that an engine's
 * repeated multiplications by them cost one chain walk each. c_api/shim/system.cpp wraps it
 * in Simbody's MobilizedBody::Custom. Internal: never installed. */
#ifndef DYN_MODEL_MOBILIZER_H
#define DYN_MODEL_MOBILIZER_H

#include "model/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Mobility i of joint J is model coordinate iq[i]: J's own coordinates first, then its
 * coupled copies (resolve.c). A custom joint's chain reads only those coordinates, so the
 * model-indexed scratch qf, uf needs only their entries. */
typedef struct dyn_mobilizer {
  const dyn_mjoint *J;
  int n, iq[12];
  double *qf, *uf;           /* (nq + 1) the chain's q and qdot, by model coordinate */
  dyn_chain_walked walk;     /* the chain walked at the q in wkey */
  double wkey[12];
  int wvalid;
  double cols[2][36], key[2][12];  /* H and HDot columns (n x 6); the q (and u) they hold */
  int valid[2];
} dyn_mobilizer;

/* the mobilizer of joint ij of mm (kept by pointer); DYN_ERR_NOMEM. dyn_mobilizer_free after
 * success and failure alike. */
dyn_status dyn_mobilizer_init(dyn_mobilizer *mb, const dyn_mmodel *mm, int ij);
void dyn_mobilizer_free(dyn_mobilizer *mb);
/* X_FM at the mobilities' coordinates q (n) */
const dyn_xform *dyn_mobilizer_transform(dyn_mobilizer *mb, const double *q);
/* H columns (n x 6: angular, linear of M's origin, in F) at q (n); with u (n) non-NULL the
 * HDot columns at (q, u) */
const double *dyn_mobilizer_columns(dyn_mobilizer *mb, const double *q, const double *u);

#ifdef __cplusplus
}
#endif

#endif
