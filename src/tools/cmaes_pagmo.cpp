// cmaes_pagmo.cpp -- the one C++ translation unit of the tools: one CMA-ES run (Hansen &
// Ostermeier 2001) from pagmo 2 (pagmo::cmaes, Debian libpagmo-dev) behind the C function
// dyn_opt_cmaes_run_impl (cmaes_glue.h), built as its own module libdynsim_pagmo.so that
// cmaes_load.c opens on first use. Restarts (IPOP) are done by the caller, in C.
//
// Parallel generations: pagmo 2.18's cmaes evaluates its offspring one by one through the
// problem's fitness and has no batch-evaluator hook. So each generation is run twice on the same
// state: first on copies of the algorithm and population whose problem only RECORDS the
// offspring it is asked about (fitness 0), then the recorded offspring are evaluated together by
// the caller's batch function (on all threads, each result in its own slot), then the real
// algorithm evolves one generation with a problem that returns the cached values. The copies
// carry the same random-number state, so the offspring are the same points, bit for bit; a point
// not in the cache (never seen so far) is evaluated on the spot, so the result never depends on
// the thread count either way.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <memory>
#include <vector>

#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>

extern "C" {
#include "tools/cmaes_glue.h"
}

namespace {

struct shared_ctx {
  int dim = 0;
  dyn_opt_batch_fn fn = nullptr;
  void *ud = nullptr;
  bool recording = false;
  std::vector<std::vector<double>> rec;
  std::map<std::vector<double>, double> cache;
  long evals = 0;
  int stop = 0;
};

struct udp {
  std::shared_ptr<shared_ctx> c;
  pagmo::vector_double fitness(const pagmo::vector_double &x) const {
    if (c->recording) {
      c->rec.push_back(x);
      return {0.0};
    }
    auto it = c->cache.find(x);
    if (it != c->cache.end()) return {it->second};
    double f = HUGE_VAL;
    if (!c->stop) {
      c->stop = c->fn(c->ud, 1, c->dim, x.data(), &f);
      c->evals++;
    }
    c->cache[x] = f;
    return {f};
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {pagmo::vector_double((size_t)c->dim, 0.0), pagmo::vector_double((size_t)c->dim, 1.0)};
  }
};

}  // namespace

extern "C" __attribute__((visibility("default"))) int dyn_opt_cmaes_run_impl(
    const dyn_opt_cmaes_def *d, const double *x0, double f0, dyn_opt_batch_fn fn, void *ud,
    double *xbest, double *fbest, long *evals) {
  try {
    auto c = std::make_shared<shared_ctx>();
    c->dim = d->dim;
    c->fn = fn;
    c->ud = ud;
    pagmo::problem prob{udp{c}};
    pagmo::population pop{prob};
    // the initial population: the start and lambda - 1 points around it (Gaussian, sigma0,
    // clipped to the cube; a seeded Box-Muller of splitmix64), scored as one batch. pagmo's
    // CMA-ES starts its mean at the population's best and stops at once on a population of
    // equal fitness, so the points must differ.
    const int dim = d->dim, lam = d->lambda;
    std::vector<double> init((size_t)lam * dim), finit((size_t)lam, HUGE_VAL);
    uint64_t s = 0x5851f42d4c957f2dULL ^ (uint64_t)d->seed;
    auto u01 = [&s]() {
      uint64_t z = (s += 0x9e3779b97f4a7c15ULL);
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
      return ((double)((z ^ (z >> 31)) >> 11) + 0.5) * 0x1.0p-53;
    };
    for (int i = 0; i < dim; i++) init[(size_t)i] = x0[i];
    for (int k = 1; k < lam; k++) {
      for (int i = 0; i < dim; i++) {
        double g = std::sqrt(-2.0 * std::log(u01())) * std::cos(6.283185307179586 * u01());
        double v = x0[i] + d->sigma0 * g;
        init[(size_t)k * dim + i] = v < 0 ? 0 : v > 1 ? 1 : v;
      }
    }
    finit[0] = f0;
    *evals = 0;
    if (lam > 1) {
      c->stop = fn(ud, lam - 1, dim, init.data() + dim, finit.data() + 1);
      *evals += lam - 1;
    }
    *fbest = f0;
    std::memcpy(xbest, x0, sizeof(double) * (size_t)d->dim);
    for (int k = 0; k < lam; k++) {
      pagmo::vector_double xk(init.begin() + (long)k * dim, init.begin() + (long)(k + 1) * dim);
      pop.push_back(xk, {finit[(size_t)k]});
      if (finit[(size_t)k] < *fbest) {
        *fbest = finit[(size_t)k];
        std::memcpy(xbest, xk.data(), sizeof(double) * (size_t)dim);
      }
    }
    // gen 1 per evolve call, memory on (the adapted state carries over between calls),
    // bounds forced (offspring clipped into the unit cube before evaluation)
    pagmo::algorithm algo{pagmo::cmaes(1u, -1, -1, -1, -1, d->sigma0, d->ftol, d->xtol, true, true,
                                       d->seed)};
    std::vector<double> flat, fv;
    while (!c->stop && *evals < d->max_evals) {
      c->recording = true;
      c->rec.clear();
      {
        pagmo::algorithm a2{algo};
        pagmo::population p2{pop};
        a2.evolve(p2);
      }
      c->recording = false;
      const size_t n = c->rec.size();
      if (n == 0) break;                                  // pagmo's own stop (ftol / xtol)
      if (*evals + (long)n > d->max_evals) break;         // no partial generations
      flat.resize(n * (size_t)d->dim);
      fv.assign(n, HUGE_VAL);
      for (size_t k = 0; k < n; k++) {
        std::memcpy(&flat[k * (size_t)d->dim], c->rec[k].data(), sizeof(double) * (size_t)d->dim);
      }
      c->cache.clear();
      c->stop = fn(ud, (int)n, d->dim, flat.data(), fv.data());
      *evals += (long)n;
      for (size_t k = 0; k < n; k++) {
        c->cache[c->rec[k]] = fv[k];
        if (fv[k] < *fbest) {  // strictly better: the first of equal values wins
          *fbest = fv[k];
          std::memcpy(xbest, c->rec[k].data(), sizeof(double) * (size_t)d->dim);
        }
      }
      if (c->stop) break;
      pop = algo.evolve(pop);
      *evals += c->evals;  // cache misses (none expected)
      c->evals = 0;
    }
    return c->stop ? 1 : 0;
  } catch (...) {
    return -1;
  }
}
