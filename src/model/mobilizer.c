/* mobilizer.c -- the SIMM custom mobilizer's cached chain (mobilizer.h): X_FM, H and HDot at one
 * q come from one walk of the joint chain (dyn_chain_walked_*: the same numbers as walking it
 * for each), kept while the joint's coordinates (and rates) stay the same. No Simbody. */
#include <stdlib.h>
#include <string.h>

#include "model/mobilizer.h"

dyn_status dyn_mobilizer_init(dyn_mobilizer *mb, const dyn_mmodel *mm, int ij) {
  memset(mb, 0, sizeof *mb);
  const dyn_mjoint *J = &mm->joint[ij];
  mb->J = J;
  mb->n = J->nq + J->nshadow;
  for (int i = 0; i < mb->n; i++) mb->iq[i] = i < J->nq ? J->q[i] : J->shadow[i - J->nq];
  mb->qf = calloc((size_t)mm->nq + 1, sizeof *mb->qf);
  mb->uf = calloc((size_t)mm->nq + 1, sizeof *mb->uf);
  return mb->qf && mb->uf ? DYN_OK : DYN_ERR_NOMEM;
}

void dyn_mobilizer_free(dyn_mobilizer *mb) {
  free(mb->qf);
  free(mb->uf);
  mb->qf = mb->uf = NULL;
}

/* the chain walked at the q in qf (this joint's entries), walked again only when they changed */
static const dyn_chain_walked *walked(dyn_mobilizer *mb) {
  int same = mb->wvalid;
  for (int i = 0; i < mb->n; i++) same = same && mb->wkey[i] == mb->qf[mb->iq[i]];
  if (!same) {
    dyn_chain_walk(&mb->J->chain, mb->qf, &mb->walk);
    for (int i = 0; i < mb->n; i++) mb->wkey[i] = mb->qf[mb->iq[i]];
    mb->wvalid = 1;
  }
  return &mb->walk;
}

const dyn_xform *dyn_mobilizer_transform(dyn_mobilizer *mb, const double *q) {
  for (int i = 0; i < mb->n; i++) mb->qf[mb->iq[i]] = q[i];
  return &walked(mb)->X;
}

const double *dyn_mobilizer_columns(dyn_mobilizer *mb, const double *q, const double *u) {
  const int dot = u != NULL;
  int same = mb->valid[dot];
  for (int i = 0; i < mb->n; i++) {
    const int iq = mb->iq[i];
    same = same && mb->key[dot][i] == q[i] && (!dot || mb->key[dot][6 + i] == u[i]);
    mb->key[dot][i] = mb->qf[iq] = q[i];
    if (dot) mb->key[dot][6 + i] = mb->uf[iq] = u[i];
  }
  double *cols = mb->cols[dot];
  if (same) return cols;
  if (dot) {
    dyn_chain_walked_hdot(walked(mb), mb->uf, mb->iq, mb->n, cols);
  } else {
    dyn_chain_walked_jacobian(walked(mb), mb->iq, mb->n, cols);
  }
  mb->valid[dot] = 1;
  return cols;
}
