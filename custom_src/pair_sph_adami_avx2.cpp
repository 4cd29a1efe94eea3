/* ----------------------------------------------------------------------
   lammps-susp: AVX2 inner loops of pair style sph/adami for fluid atoms

   The same arithmetic as the scalar loops in pair_sph_adami.cpp (kernel and force formulas
   there), on four neighbours at a time: their AtomState rows are loaded whole (one cache
   line each, 64-byte aligned) and transposed into four-lane vectors; pairs beyond the
   support get W = dW/dr = 0 through a mask; the contributions to the neighbours
   (n_j, F_j) are scattered one by one. Results differ from the scalar loops by round-off
   only (fused multiply-adds, the order of the sums over j).

   Compiled for AVX2 and FMA through the target attribute, so the plugin still loads on any
   x86-64 CPU; PairSPHAdami uses these loops only when the CPU has both (and simd yes).
------------------------------------------------------------------------- */

#include "pair_sph_adami.h"

#include "atom.h"
#include "neigh_list.h"

#if SUSP_HAVE_AVX2
#include <immintrin.h>
#endif

using namespace LAMMPS_NS;

bool PairSPHAdami::cpu_has_avx2()
{
#if SUSP_HAVE_AVX2
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return false;
#endif
}

#if SUSP_HAVE_AVX2

#define SUSP_AVX2 __attribute__((target("avx2,fma")))

namespace {

// columns of four 4-double rows r0..r3: c0 = (r0[0], r1[0], r2[0], r3[0]), ...
SUSP_AVX2 inline void transpose4(__m256d r0, __m256d r1, __m256d r2, __m256d r3, __m256d &c0,
                                 __m256d &c1, __m256d &c2, __m256d &c3)
{
  const __m256d t0 = _mm256_unpacklo_pd(r0, r1);    // r0[0] r1[0] r0[2] r1[2]
  const __m256d t1 = _mm256_unpackhi_pd(r0, r1);    // r0[1] r1[1] r0[3] r1[3]
  const __m256d t2 = _mm256_unpacklo_pd(r2, r3);
  const __m256d t3 = _mm256_unpackhi_pd(r2, r3);
  c0 = _mm256_permute2f128_pd(t0, t2, 0x20);
  c1 = _mm256_permute2f128_pd(t1, t3, 0x20);
  c2 = _mm256_permute2f128_pd(t0, t2, 0x31);
  c3 = _mm256_permute2f128_pd(t1, t3, 0x31);
}

SUSP_AVX2 inline double hsum(__m256d v)
{
  const __m128d s = _mm_add_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd(v, 1));
  return _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)));
}

}    // namespace

/* ----------------------------------------------------------------------
   density pass, atom i: returns sum_j W_ij over its list, adds W_ij to nd[j], and appends
   the solid-fluid pairs to out: for a fluid i those with a solid j (state[j].v[0] != 0
   during this pass), for a solid i (SOLID_I, not an atom of a rigid body) those with a
   fluid j
------------------------------------------------------------------------- */

template <int NEWTON, int SOLID_I>
SUSP_AVX2 double PairSPHAdami::density_row_avx2(int i, const int *jlist, int jnum, double *nd,
                                                KernelPair *out, int &nout) const
{
  const AtomState *_noalias const st = state;
  const int nlocal = atom->nlocal;
  const double inv_r = inv_cut, wn = w_norm, cutsq_one = cut * cut;
  const __m256d xi = _mm256_set1_pd(st[i].x[0]);
  const __m256d yi = _mm256_set1_pd(st[i].x[1]);
  const __m256d zi = _mm256_set1_pd(st[i].x[2]);
  const __m256d cutsq_v = _mm256_set1_pd(cutsq_one), inv_r_v = _mm256_set1_pd(inv_r);
  const __m256d wn_v = _mm256_set1_pd(wn), one = _mm256_set1_pd(1.0);
  const __m256d six = _mm256_set1_pd(6.0), c35_3 = _mm256_set1_pd(35.0 / 3.0);
  const __m256d zero = _mm256_setzero_pd();
  __m256d acc = zero;
  alignas(32) double wk[4];

  int jj = 0;
  for (; jj + 4 <= jnum; jj += 4) {
    const int j[4] = {jlist[jj] & NEIGHMASK, jlist[jj + 1] & NEIGHMASK,
                      jlist[jj + 2] & NEIGHMASK, jlist[jj + 3] & NEIGHMASK};
    __m256d xj, yj, zj, solid;
    transpose4(_mm256_load_pd(st[j[0]].x), _mm256_load_pd(st[j[1]].x),
               _mm256_load_pd(st[j[2]].x), _mm256_load_pd(st[j[3]].x), xj, yj, zj, solid);
    const __m256d dx = _mm256_sub_pd(xi, xj);
    const __m256d dy = _mm256_sub_pd(yi, yj);
    const __m256d dz = _mm256_sub_pd(zi, zj);
    const __m256d rsq = _mm256_fmadd_pd(dz, dz, _mm256_fmadd_pd(dy, dy, _mm256_mul_pd(dx, dx)));
    const __m256d inside = _mm256_cmp_pd(rsq, cutsq_v, _CMP_LT_OQ);
    const int mask = _mm256_movemask_pd(inside);
    if (!mask) continue;
    // W = wn (1-q)^6 (1 + 6q + 35/3 q^2)
    const __m256d q = _mm256_mul_pd(_mm256_sqrt_pd(rsq), inv_r_v);
    const __m256d a = _mm256_sub_pd(one, q);
    const __m256d a2 = _mm256_mul_pd(a, a);
    const __m256d a6 = _mm256_mul_pd(_mm256_mul_pd(a2, a2), a2);
    const __m256d poly = _mm256_fmadd_pd(q, _mm256_fmadd_pd(q, c35_3, six), one);
    const __m256d w = _mm256_and_pd(_mm256_mul_pd(_mm256_mul_pd(wn_v, a6), poly), inside);
    acc = _mm256_add_pd(acc, w);
    _mm256_store_pd(wk, w);
    for (int k = 0; k < 4; k++)
      if (NEWTON || j[k] < nlocal) nd[j[k]] += wk[k];
    const int other = mask & _mm256_movemask_pd(_mm256_cmp_pd(solid, zero, SOLID_I ? _CMP_EQ_OQ
                                                                                 : _CMP_NEQ_OQ));
    if (other)
      for (int k = 0; k < 4; k++)
        if (other & (1 << k)) out[nout++] = SOLID_I ? KernelPair{i, j[k], wk[k]}
                                                    : KernelPair{j[k], i, wk[k]};
  }
  double ni = hsum(acc);
  const double xs = st[i].x[0], ys = st[i].x[1], zs = st[i].x[2];
  for (; jj < jnum; jj++) {
    const int j = jlist[jj] & NEIGHMASK;
    const double delx = xs - st[j].x[0], dely = ys - st[j].x[1], delz = zs - st[j].x[2];
    const double rsq = delx * delx + dely * dely + delz * delz;
    if (rsq >= cutsq_one) continue;
    const double q = sqrt(rsq) * inv_r;
    const double a = 1.0 - q;
    const double a2 = a * a;
    const double w = wn * a2 * a2 * a2 * (1.0 + 6.0 * q + (35.0 / 3.0) * q * q);
    ni += w;
    if (NEWTON || j < nlocal) nd[j] += w;
    if (SOLID_I ? st[j].v[0] == 0.0 : st[j].v[0] != 0.0)
      out[nout++] = SOLID_I ? KernelPair{i, j, w} : KernelPair{j, i, w};
  }
  return ni;
}

/* ----------------------------------------------------------------------
   force pass, fluid atom i: adds F_ij to fi[0..2] and subtracts it from f[j]; with
   UNIFORM_MU every pair has the fluid's viscosity, else mu_ij of the pair's types
------------------------------------------------------------------------- */

template <int NEWTON, int UNIFORM_MU>
SUSP_AVX2 void PairSPHAdami::force_row_avx2(int i, const int *jlist, int jnum, dbl3 *f,
                                            double *fi) const
{
  const AtomState *_noalias const st = state;
  const AtomState &si = st[i];
  const int nlocal = atom->nlocal;
  const double inv_r = inv_cut, dwr_norm = dw_norm * inv_cut, cutsq_one = cut * cut;
  const int *type = atom->type;
  const double *mu_i = mu_ij[type[i]];
  const __m256d xi = _mm256_set1_pd(si.x[0]), yi = _mm256_set1_pd(si.x[1]);
  const __m256d zi = _mm256_set1_pd(si.x[2]);
  const __m256d vxi = _mm256_set1_pd(si.v[0]), vyi = _mm256_set1_pd(si.v[1]);
  const __m256d vzi = _mm256_set1_pd(si.v[2]);
  const __m256d pn2i = _mm256_set1_pd(si.pn2), inv_n2i = _mm256_set1_pd(si.inv_n2);
  const __m256d cutsq_v = _mm256_set1_pd(cutsq_one), inv_r_v = _mm256_set1_pd(inv_r);
  const __m256d dwr_v = _mm256_set1_pd(dwr_norm), mu_uniform_v = _mm256_set1_pd(mu_uniform);
  const __m256d one = _mm256_set1_pd(1.0), five = _mm256_set1_pd(5.0);
  __m256d fxa = _mm256_setzero_pd(), fya = fxa, fza = fxa;
  alignas(32) double fzk[4];

  int jj = 0;
  for (; jj + 4 <= jnum; jj += 4) {
    const int j[4] = {jlist[jj] & NEIGHMASK, jlist[jj + 1] & NEIGHMASK,
                      jlist[jj + 2] & NEIGHMASK, jlist[jj + 3] & NEIGHMASK};
    __m256d xj, yj, zj, vxj, vyj, vzj, pn2j, inv_n2j;
    transpose4(_mm256_load_pd(st[j[0]].x), _mm256_load_pd(st[j[1]].x),
               _mm256_load_pd(st[j[2]].x), _mm256_load_pd(st[j[3]].x), xj, yj, zj, vxj);
    const __m256d dx = _mm256_sub_pd(xi, xj);
    const __m256d dy = _mm256_sub_pd(yi, yj);
    const __m256d dz = _mm256_sub_pd(zi, zj);
    const __m256d rsq = _mm256_fmadd_pd(dz, dz, _mm256_fmadd_pd(dy, dy, _mm256_mul_pd(dx, dx)));
    const __m256d inside = _mm256_cmp_pd(rsq, cutsq_v, _CMP_LT_OQ);
    if (!_mm256_movemask_pd(inside)) continue;
    transpose4(_mm256_load_pd(st[j[0]].x + 4), _mm256_load_pd(st[j[1]].x + 4),
               _mm256_load_pd(st[j[2]].x + 4), _mm256_load_pd(st[j[3]].x + 4), vyj, vzj, pn2j,
               inv_n2j);
    // dW/dr / r = dwr_norm (1-q)^5 (1 + 5q)
    const __m256d q = _mm256_mul_pd(_mm256_sqrt_pd(rsq), inv_r_v);
    const __m256d a = _mm256_sub_pd(one, q);
    const __m256d a2 = _mm256_mul_pd(a, a);
    const __m256d a5 = _mm256_mul_pd(_mm256_mul_pd(a2, a2), a);
    const __m256d dwr = _mm256_and_pd(
        _mm256_mul_pd(_mm256_mul_pd(dwr_v, a5), _mm256_fmadd_pd(five, q, one)), inside);
    // fpress = -(p_i/n_i^2 + p_j/n_j^2) dW/dr / r, fvisc = (1/n_i^2 + 1/n_j^2) mu dW/dr / r
    const __m256d fpress = _mm256_mul_pd(_mm256_add_pd(pn2i, pn2j), dwr);
    const __m256d mu_v = UNIFORM_MU ? mu_uniform_v
                                    : _mm256_set_pd(mu_i[type[j[3]]], mu_i[type[j[2]]],
                                                    mu_i[type[j[1]]], mu_i[type[j[0]]]);
    const __m256d fvisc = _mm256_mul_pd(_mm256_mul_pd(_mm256_add_pd(inv_n2i, inv_n2j), mu_v), dwr);
    const __m256d fx = _mm256_fmsub_pd(fvisc, _mm256_sub_pd(vxi, vxj), _mm256_mul_pd(fpress, dx));
    const __m256d fy = _mm256_fmsub_pd(fvisc, _mm256_sub_pd(vyi, vyj), _mm256_mul_pd(fpress, dy));
    const __m256d fz = _mm256_fmsub_pd(fvisc, _mm256_sub_pd(vzi, vzj), _mm256_mul_pd(fpress, dz));
    fxa = _mm256_add_pd(fxa, fx);
    fya = _mm256_add_pd(fya, fy);
    fza = _mm256_add_pd(fza, fz);
    // (fx, fy) of pairs 0, 2 and 1, 3; fz one by one
    const __m256d xy02 = _mm256_unpacklo_pd(fx, fy);
    const __m256d xy13 = _mm256_unpackhi_pd(fx, fy);
    const __m128d xy[4] = {_mm256_castpd256_pd128(xy02), _mm256_castpd256_pd128(xy13),
                           _mm256_extractf128_pd(xy02, 1), _mm256_extractf128_pd(xy13, 1)};
    _mm256_store_pd(fzk, fz);
    for (int k = 0; k < 4; k++) {
      if (!NEWTON && j[k] >= nlocal) continue;
      double *fj = &f[j[k]].x;
      _mm_storeu_pd(fj, _mm_sub_pd(_mm_loadu_pd(fj), xy[k]));
      fj[2] -= fzk[k];
    }
  }
  double fxi = hsum(fxa), fyi = hsum(fya), fzi = hsum(fza);
  for (; jj < jnum; jj++) {
    const int j = jlist[jj] & NEIGHMASK;
    const AtomState &sj = st[j];
    const double delx = si.x[0] - sj.x[0];
    const double dely = si.x[1] - sj.x[1];
    const double delz = si.x[2] - sj.x[2];
    const double rsq = delx * delx + dely * dely + delz * delz;
    if (rsq >= cutsq_one) continue;
    const double q = sqrt(rsq) * inv_r;
    const double a = 1.0 - q;
    const double a2 = a * a;
    const double dwr = dwr_norm * a2 * a2 * a * (1.0 + 5.0 * q);
    const double fpress = -(si.pn2 + sj.pn2) * dwr;
    const double mu = UNIFORM_MU ? mu_uniform : mu_i[type[j]];
    const double fvisc = (si.inv_n2 + sj.inv_n2) * mu * dwr;
    const double fx = fpress * delx + fvisc * (si.v[0] - sj.v[0]);
    const double fy = fpress * dely + fvisc * (si.v[1] - sj.v[1]);
    const double fz = fpress * delz + fvisc * (si.v[2] - sj.v[2]);
    fxi += fx;
    fyi += fy;
    fzi += fz;
    if (NEWTON || j < nlocal) {
      f[j].x -= fx;
      f[j].y -= fy;
      f[j].z -= fz;
    }
  }
  fi[0] += fxi;
  fi[1] += fyi;
  fi[2] += fzi;
}

template double PairSPHAdami::density_row_avx2<0, 0>(int, const int *, int, double *,
                                                     KernelPair *, int &) const;
template double PairSPHAdami::density_row_avx2<0, 1>(int, const int *, int, double *,
                                                     KernelPair *, int &) const;
template double PairSPHAdami::density_row_avx2<1, 0>(int, const int *, int, double *,
                                                     KernelPair *, int &) const;
template double PairSPHAdami::density_row_avx2<1, 1>(int, const int *, int, double *,
                                                     KernelPair *, int &) const;
template void PairSPHAdami::force_row_avx2<0, 0>(int, const int *, int, dbl3 *, double *) const;
template void PairSPHAdami::force_row_avx2<0, 1>(int, const int *, int, dbl3 *, double *) const;
template void PairSPHAdami::force_row_avx2<1, 0>(int, const int *, int, dbl3 *, double *) const;
template void PairSPHAdami::force_row_avx2<1, 1>(int, const int *, int, dbl3 *, double *) const;

#endif
