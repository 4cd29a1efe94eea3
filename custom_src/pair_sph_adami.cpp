/* ----------------------------------------------------------------------
   lammps-susp: pair style sph/adami, the CPU version

   The model's formulas are in sph_adami_model.h. Solid-solid pairs get no force. With
   "rigid yes", solid atoms with a non-zero molecule ID are rigid bodies, and two changes make
   the torque on a body right (see the manual page):
   (1) two atoms of one body get the viscous term with their own velocities,
         F_ij = (1/n_i^2 + 1/n_j^2) mu (v_i - v_j)/r_ij dW/dr,
       which sums to zero over the body but not its torque: the Morris form discretises the
       non-symmetric stress mu grad v, whose traction alone turns a sphere in shear at
       1.5 gamma_dot/2; the couple of that stress inside the body, -2 mu omega per volume,
       restores the torque of the symmetric stress, 8 pi mu a^3 (Omega - omega);
   (2) Adami's extrapolation uses the fluid velocity relative to the body's rigid motion,
       with omega fitted to the velocities of the body's atoms around each solid atom (exact
       for rigid motion), so that fluid turning with the body exerts no viscous force on it.

   Passes per step, each over the half neighbour list or less:
     1. density: n_i, and the list of solid-fluid pairs with their W
        (reverse comm of n with newton_pair on; forward comm of n to ghosts)
     2. equation of state for every owned and ghost atom
     3. Adami sums over the cached solid-fluid pairs only
        (reverse comm of the sums with newton_pair on; forward comm of p*, v*)
     4. forces; with "transport p_b" also the background-pressure force of the transport
        velocity of fluid atoms (reverse comm of it with newton_pair on), which fix
        sph/adami/transport adds to their positions
------------------------------------------------------------------------- */

#include "pair_sph_adami.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "neigh_list.h"
#include "neighbor.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>

using namespace LAMMPS_NS;

using namespace SPHAdamiModel;

/* ---------------------------------------------------------------------- */

PairSPHAdami::PairSPHAdami(LAMMPS *lmp) :
    PairSPHAdamiBase(lmp), nmax(0), ndens(nullptr), press(nullptr), nsolid(nullptr),
    solid(nullptr), output(nullptr), noutput(0), fraction_now(1), ftrans(nullptr), ntrans(0),
    solid_row(nullptr),
    sums(nullptr), nsum(0), maxrows(0), rows_build(-1), rows_nall(0), rows_count(0),
    rows_local(0), state(nullptr), nthreads(1), ndens_thr(1), force_thr(3), sums_thr(1),
    trans_thr(3),
    split_build(-1), split_inum(0), split_nt(0), simd(0), simd_extract(0.0),
    comm_stage(COMM_DENSITY)
{
  comm_forward = 4;
  comm_reverse = NSUM;
}

/* ---------------------------------------------------------------------- */

PairSPHAdami::~PairSPHAdami()
{
  memory->destroy(ndens);
  memory->destroy(press);
  memory->destroy(nsolid);
  memory->destroy(solid);
  memory->destroy(output);
  memory->destroy(solid_row);
  memory->destroy(sums);
  memory->destroy(ftrans);
  free(state);
}

/* ---------------------------------------------------------------------- */

void PairSPHAdami::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  grow_peratom();
  grow_transport();
  fraction_now = fraction_wanted();

  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  const int inum = list->inum;
  const int newton = force->newton_pair;
  // per-pair virial (per-atom virial or no f.r shortcut) is tallied by one thread; the
  // style has no energy, so energy requests need no tally
  const int tally = vflag_either;
  const int transport = transport_p > 0.0;
  const int nt = SuspThreads::thread_count(nthreads, tally, inum);
  grow_thread_arrays(nt);
  // threads share the list by work (list lengths), not by atom count; the shares depend on
  // the list only, so they are redone when it was built anew
  const bool resplit = neighbor->ncalls != split_build || inum != split_inum || nt != split_nt;
  split_build = neighbor->ncalls;
  split_inum = inum;
  split_nt = nt;
  if (resplit) balance(nt, false, split_density);

  // ---- 1. density, solid-fluid and body pairs; positions into the state rows first (the
  // AVX2 loops read them there) and the solid flags
#if defined(_OPENMP)
#pragma omp parallel num_threads(nt)
#endif
  {
    const int tid = susp_thread_id();
    {
      const auto *x = (const dbl3 *) atom->x[0];
      const int *type = atom->type;
      int lo, hi;
      SuspThreads::thread_range(nall, tid, nt, lo, hi);
      for (int i = lo; i < hi; i++) {
        state[i].x[0] = x[i].x;
        state[i].x[1] = x[i].y;
        state[i].x[2] = x[i].z;
        solid[i] = (kind[type[i]] == SOLID) ? 1 : 0;
        ndens[i] = 0.0;    // thread 0 sums into it, the others into their (zero) copies
      }
      if (transport)
        for (int i = lo; i < hi; i++) ftrans[i][0] = ftrans[i][1] = ftrans[i][2] = 0.0;
    }
#if defined(_OPENMP)
#pragma omp barrier
#endif
    const int from = split_density[tid], to = split_density[tid + 1];
    double *nd = ndens_thr.slot(tid, ndens);
    sf_pairs[tid].n = solid_pairs[tid].n = body_pairs[tid].n = 0;
    if (newton)
      density_range<1>(from, to, nd, sf_pairs[tid], solid_pairs[tid], body_pairs[tid]);
    else
      density_range<0>(from, to, nd, sf_pairs[tid], solid_pairs[tid], body_pairs[tid]);
  }
  ndens_thr.reduce(ndens, nt, nall, newton ? nlocal : 0);
  if (newton) {
    comm_stage = COMM_DENSITY;
    comm->reverse_comm(this, 1);
  }
  // ---- 2. equation of state of owned atoms with their self term W(0), then of ghosts with
  // the owners' densities
  const double w0 = kernel.w_norm;
#if defined(_OPENMP)
#pragma omp parallel num_threads(nt)
#endif
  {
    int lo, hi;
    SuspThreads::thread_range(nlocal, susp_thread_id(), nt, lo, hi);
    for (int i = lo; i < hi; i++) ndens[i] += w0;
    equation_of_state(lo, hi);
  }
  comm_stage = COMM_DENSITY;
  comm->forward_comm(this, 1);
#if defined(_OPENMP)
#pragma omp parallel num_threads(nt)
#endif
  {
    int lo, hi;
    SuspThreads::thread_range(nall - nlocal, susp_thread_id(), nt, lo, hi);
    equation_of_state(nlocal + lo, nlocal + hi);
  }

  // ---- 3. Adami values of solid atoms
  adami_pass(nt);

  // ---- 4. forces: the force pass skips the lists of solid atoms, whose fluid pairs each
  // thread takes from its own density pass
  if (resplit) balance(nt, true, split_force);
#if defined(_OPENMP)
#pragma omp parallel num_threads(nt)
#endif
  {
    const int tid = susp_thread_id();
    const int from = split_force[tid], to = split_force[tid + 1];
    double *fr = force_thr.slot(tid, atom->f[0]);
    double *ftr = transport ? trans_thr.slot(tid, ftrans[0]) : nullptr;
    if (newton) {
      if (transport)
        force_pass<1, 1>(from, to, tally, fr, ftr, tid);
      else
        force_pass<1, 0>(from, to, tally, fr, ftr, tid);
    } else {
      if (transport)
        force_pass<0, 1>(from, to, tally, fr, ftr, tid);
      else
        force_pass<0, 0>(from, to, tally, fr, ftr, tid);
    }
  }
  force_thr.reduce(atom->f[0], nt, newton ? nall : nlocal, newton ? nlocal : 0);
  if (transport) {
    trans_thr.reduce(ftrans[0], nt, newton ? nall : nlocal, newton ? nlocal : 0);
    if (newton) {
      comm_stage = COMM_TRANSPORT;
      comm->reverse_comm(this, 3);
    }
  }

  if (vflag_fdotr && !SuspThreads::virial_fdotr(atom->f[0], atom->x[0], nall, nlocal, nt,
                                              neighbor->includegroup, virial))
    virial_fdotr_compute();
}

/* ----------------------------------------------------------------------
   pass 4 of one thread: the force loops chosen by the step's needs
------------------------------------------------------------------------- */

template <int NEWTON, int TRANSPORT>
void PairSPHAdami::force_pass(int from, int to, int tally, double *fr, double *ftr, int tid)
{
  const PairBuffer &solidp = solid_pairs[tid], &bodyp = body_pairs[tid];
  if (tally)
    force_range<NEWTON, 1, 0, TRANSPORT>(from, to, fr, ftr, solidp, bodyp);
  else if (uniform_mu)
    force_range<NEWTON, 0, 1, TRANSPORT>(from, to, fr, ftr, solidp, bodyp);
  else
    force_range<NEWTON, 0, 0, TRANSPORT>(from, to, fr, ftr, solidp, bodyp);
}

/* ----------------------------------------------------------------------
   bounds[t], t = 0..nt: ilist ranges of equal work, a list's length taken as its work
   (with fluid_only, solid atoms' lists count as nothing)
------------------------------------------------------------------------- */

void PairSPHAdami::balance(int nt, bool fluid_only, std::vector<int> &bounds)
{
  const int inum = list->inum;
  bounds.assign(nt + 1, inum);
  bounds[0] = 0;
  if (nt == 1) return;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  const int *type = atom->type;
  auto work = [&](int ii) {
    const int i = ilist[ii];
    return (fluid_only && kind[type[i]] != FLUID) ? 1.0 : 1.0 + numneigh[i];
  };
  // with fluid_only, thread t also has the solid pairs it found: its share of the lists
  // is smaller by their work, a scalar pair costing about 1.75 list entries of the
  // vector loops (docs/performance.md); the counts of the step the list was built
  // serve until the next build
  const double pair_work = simd ? 1.75 : 1.0;
  std::vector<double> extra(nt, 0.0);
  if (fluid_only)
    for (int t = 0; t < nt; t++) extra[t] = pair_work * solid_pairs[t].n;
  double total = 0.0;
  for (int ii = 0; ii < inum; ii++) total += work(ii);
  for (int t = 0; t < nt; t++) total += extra[t];
  double sum = 0.0, target = total / nt - extra[0];
  int t = 1;
  for (int ii = 0; ii < inum && t < nt; ii++) {
    sum += work(ii);
    while (t < nt && sum >= target) {
      bounds[t] = ii + 1;
      target += total / nt - extra[t];
      t++;
    }
  }
}

/* ----------------------------------------------------------------------
   pass 1 over the atoms ilist[iifrom..iito): n_i = sum_j W_ij over the half list (self term
   added later) into nd; solid-fluid pairs with their W into sfp (lists of fluid atoms) and
   solidp (lists of solid atoms); with rigid yes, pairs of atoms of one body into bodyp.
   A row runs in AVX2 where it can (not for atoms of a rigid body, whose body pairs the
   scalar row records).
------------------------------------------------------------------------- */

template <int NEWTON>
void PairSPHAdami::density_range(int iifrom, int iito, double *nd, PairBuffer &sfp,
                                 PairBuffer &solidp, PairBuffer &bodyp)
{
  const int *type = atom->type;
  const tagint *molecule = (rigid && atom->molecule_flag) ? atom->molecule : nullptr;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;

  for (int ii = iifrom; ii < iito; ii++) {
    const int i = ilist[ii];
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    const bool solid_i = kind[type[i]] == SOLID;
    PairBuffer &pairs = solid_i ? solidp : sfp;
    pairs.reserve_more(jnum);
    KernelPair *out = pairs.data.data() + pairs.n;
    int nout = 0;
    const tagint imol = (solid_i && molecule) ? molecule[i] : 0;
    double ni;
#if SUSP_HAVE_AVX2
    if (simd && imol == 0)
      ni = solid_i ? density_row_avx2<NEWTON, 1>(i, jlist, jnum, nd, out, nout)
                   : density_row_avx2<NEWTON, 0>(i, jlist, jnum, nd, out, nout);
    else
#endif
      ni = solid_i ? density_row<NEWTON, 1>(i, jlist, jnum, nd, out, nout, imol, bodyp)
                   : density_row<NEWTON, 0>(i, jlist, jnum, nd, out, nout, imol, bodyp);
    pairs.n += nout;
    nd[i] += ni;
  }
}

/* ----------------------------------------------------------------------
   one row of pass 1, scalar (the AVX2 row's contract): returns sum_j W_ij over the list of
   atom i, adds W_ij to nd[j], appends to out the pairs with a solid j (fluid i) or a fluid
   j (SOLID_I), and to bodyp the pairs of two atoms of body imol (imol != 0)
------------------------------------------------------------------------- */

template <int NEWTON, int SOLID_I>
double PairSPHAdami::density_row(int i, const int *jlist, int jnum, double *nd,
                                 KernelPair *out, int &nout, tagint imol, PairBuffer &bodyp)
{
  const auto *_noalias const x = (const dbl3 *) atom->x[0];
  const int *_noalias const type = atom->type;
  const int *_noalias const kindt = kind;
  const tagint *molecule = atom->molecule;
  const int nlocal = atom->nlocal;
  // members as local constants: the stores into nd could alias them otherwise
  const double cutsq_one = kernel.cutsq;
  const double inv_r = kernel.inv_cut, wn = kernel.w_norm;
  const double xtmp = x[i].x, ytmp = x[i].y, ztmp = x[i].z;
  double ni = 0.0;
  for (int jj = 0; jj < jnum; jj++) {
    const int j = jlist[jj] & NEIGHMASK;
    const double delx = xtmp - x[j].x;
    const double dely = ytmp - x[j].y;
    const double delz = ztmp - x[j].z;
    const double rsq = delx * delx + dely * dely + delz * delz;
    if (rsq >= cutsq_one) continue;
    const double w = kernel_w(rsq, inv_r, wn);
    ni += w;
    if (NEWTON || j < nlocal) nd[j] += w;
    const int jkind = kindt[type[j]];
    if (!SOLID_I) {
      if (jkind == SOLID) out[nout++] = {j, i, w};
    } else if (jkind == FLUID) {
      out[nout++] = {i, j, w};
    } else if (imol != 0 && molecule[j] == imol) {
      bodyp.reserve_more(1);
      bodyp.data[bodyp.n++] = {i, j, w};
    }
  }
  return ni;
}

/* ----------------------------------------------------------------------
   pass 2: pressure of fluid atoms, the state the force pass reads of every atom
------------------------------------------------------------------------- */

void PairSPHAdami::equation_of_state(int first, int last)
{
  double **v = atom->v;
  int *type = atom->type;
  double *mass = atom->mass;
  double *rmass = atom->rmass;
  const double inv_rho0 = 1.0 / rho0;

  for (int i = first; i < last; i++) {
    const double n = ndens[i];
    AtomState &st = state[i];    // x set before the density pass
    st.inv_n2 = 1.0 / (n * n);
    if (kind[type[i]] != FLUID) continue;
    const double m = rmass ? rmass[i] : mass[type[i]];
    press[i] = tait_pressure(m * n * inv_rho0, tait_b, p0);
    st.pn2 = press[i] * st.inv_n2;
    st.v[0] = v[i][0];
    st.v[1] = v[i][1];
    st.v[2] = v[i][2];
  }
}

/* ----------------------------------------------------------------------
   pass 3: Adami sums over the solid-fluid pairs, the rigid-motion fit over the body pairs,
   the solid fraction; then p*, v* of solid atoms
------------------------------------------------------------------------- */

void PairSPHAdami::adami_pass(int nt)
{
  double **x = atom->x;
  double **v = atom->v;
  int *type = atom->type;
  double *mass = atom->mass;
  double *rmass = atom->rmass;
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  const int newton_pair = force->newton_pair;
  if (!have_solid) {
    for (int i = 0; i < nall; i++) nsolid[i] = 0.0;
    return;
  }
  // each thread adds the pairs it found into its own copy of the sums and of nsolid (thread
  // 0 into the atoms' arrays); the copies are summed afterwards. The fluid atoms' nsolid
  // serves the solid fraction only: not on the steps fix pair does not ask for it
  const bool fraction = fraction_now;
  const int nrowvals = solid_rows(nall) * nsum;
  const int *row = solid_row;
  sums_thr.grow(nt, maxrows * nsum);
#if defined(_OPENMP)
#pragma omp parallel num_threads(nt)
#endif
  {
    const int tid = susp_thread_id();
    // thread 0 sums into the atoms' arrays, cleared by all threads; the others into their
    // (zero) copies; ndens_thr is free again after the density pass
    int lo, hi;
    if (fraction) {
      SuspThreads::thread_range(nall, tid, nt, lo, hi);
      for (int i = lo; i < hi; i++) nsolid[i] = 0.0;
    }
    SuspThreads::thread_range(nrowvals, tid, nt, lo, hi);
    for (int k = lo; k < hi; k++) sums[0][k] = 0.0;
#if defined(_OPENMP)
#pragma omp barrier
#endif
    double *ns = fraction ? ndens_thr.slot(tid, nsolid) : nullptr;
    double *sm = sums_thr.slot(tid, sums[0]);
    for (const auto *buffers : {&sf_pairs, &solid_pairs}) {
      const PairBuffer &buffer = (*buffers)[tid];
      for (int k = 0; k < buffer.n; k++) {
        const KernelPair &pr = buffer.data[k];
        const int s = pr.s, f = pr.f;
        const double w = pr.w;
        if (fraction && (newton_pair || f < nlocal)) ns[f] += w;
        if (!newton_pair && s >= nlocal) continue;
        const double rho_f = (rmass ? rmass[f] : mass[type[f]]) * ndens[f];
        adami_add(sm + (size_t) row[s] * nsum, w, press[f], v[f][0], v[f][1], v[f][2], rho_f,
                  x[s][0] - x[f][0], x[s][1] - x[f][1], x[s][2] - x[f][2]);
      }
    }

    // rigid-motion fit: v_j - v_i = omega x (x_j - x_i) for atoms i, j of one body
    const PairBuffer &buffer = body_pairs[tid];
    for (int k = 0; k < buffer.n; k++) {
      const KernelPair &pr = buffer.data[k];
      const int i = pr.s, j = pr.f;    // i owned (from the half list)
      const double w = pr.w;
      const double d[3] = {x[j][0] - x[i][0], x[j][1] - x[i][1], x[j][2] - x[i][2]};
      const double dv[3] = {v[j][0] - v[i][0], v[j][1] - v[i][1], v[j][2] - v[i][2]};
      double m[9];
      rigid_fit_terms(w, d, dv, m);
      double *fit_i = sm + (size_t) row[i] * nsum + FIT_M;
      for (int c = 0; c < 9; c++) fit_i[c] += m[c];
      if (newton_pair || j < nlocal) {
        double *fit_j = sm + (size_t) row[j] * nsum + FIT_M;
        for (int c = 0; c < 9; c++) fit_j[c] += m[c];
      }
    }
  }
  sums_thr.reduce(sums[0], nt, nrowvals, newton_pair ? rows_local * nsum : 0);
  if (fraction) ndens_thr.reduce(nsolid, nt, nall, newton_pair ? nlocal : 0);

  if (newton_pair) {
    comm_stage = COMM_ADAMI_SUMS;
    comm->reverse_comm(this, NSUM);
  }
  const tagint *molecule = (rigid && atom->molecule_flag) ? atom->molecule : nullptr;

#if defined(_OPENMP)
#pragma omp parallel for num_threads(nt) schedule(static)
#endif
  for (int i = 0; i < nlocal; i++) {
    if (row[i] < 0) continue;
    const double *sum = sums[row[i]];
    // the solid neighbours' share of n_i: all but the fluid neighbours
    nsolid[i] = ndens[i] - sum[SUM_W];
    AtomState &st = state[i];
    adami_state(sum, v[i][0], v[i][1], v[i][2], gravity[0], gravity[1], gravity[2], p0,
                molecule && molecule[i] != 0, press[i], st.v[0], st.v[1], st.v[2]);
    st.pn2 = press[i] * st.inv_n2;
  }

  comm_stage = COMM_SOLID_STATE;
  comm->forward_comm(this, 4);
}

/* ----------------------------------------------------------------------
   pass 4 over the atoms ilist[iifrom..iito): pressure and viscous forces into fr (3 per
   atom), Newton's third law on every pair. A fluid atom i needs nothing of j's kind (a
   solid j carries p*, v* in its state); a solid i skips solid j, except (rigid yes) an atom
   of its own body. TRANSPORT: the transport velocity's background-pressure force of the
   fluid atoms into ftr (3 per atom), from every neighbour, fluid or solid.
------------------------------------------------------------------------- */

template <int NEWTON, int TALLY, int UNIFORM_MU, int TRANSPORT>
void PairSPHAdami::force_range(int iifrom, int iito, double *fr, double *ftr,
                               const PairBuffer &solidp, const PairBuffer &bodyp)
{
  const AtomState *_noalias const st = state;
  auto *_noalias const f = (dbl3 *) fr;
  const int *_noalias const type = atom->type;
  const int *_noalias const kindt = kind;
  const int nlocal = atom->nlocal;
  const double cutsq_one = kernel.cutsq;
  const double inv_r = kernel.inv_cut;
  const double dwr_norm = kernel.dwr_norm;
  const double mu_fluid = mu_uniform;
  const double p_b = transport_p;
  auto *_noalias const ft = (dbl3 *) ftr;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;

  // F~_ij = -p_b (1/n_i^2 + 1/n_j^2) dW/dr e_ij on the fluid atoms of the pair
  auto transport_pair = [&](int i, int j, bool fluid_i, bool fluid_j, const AtomState &si,
                            const AtomState &sj, double delx, double dely, double delz,
                            double dwr) {
    const double t = transport_factor(si.inv_n2, sj.inv_n2, dwr, p_b);
    if (fluid_i) {
      ft[i].x += t * delx;
      ft[i].y += t * dely;
      ft[i].z += t * delz;
    }
    if (fluid_j && (NEWTON || j < nlocal)) {
      ft[j].x -= t * delx;
      ft[j].y -= t * dely;
      ft[j].z -= t * delz;
    }
  };

  // F_ij = -(p_i/n_i^2 + p_j/n_j^2) dW/dr e_ij + (1/n_i^2 + 1/n_j^2) mu (v_i - v_j)/r dW/dr,
  // F_ji = -F_ij; a solid's state carries p*, v*
  // (viscous central or mixed: 1 - beta of the Morris term and beta of its central form,
  // central_viscous_factor, along e_ij)
  const double beta = visc_beta, morris_part = 1.0 - visc_beta;
  auto apply = [&](int i, int j, const AtomState &si, const AtomState &sj, double delx,
                   double dely, double delz, double dwr, double mu, double &fxi, double &fyi,
                   double &fzi) {
    double fx, fy, fz;
    const double dvx = si.v[0] - sj.v[0], dvy = si.v[1] - sj.v[1], dvz = si.v[2] - sj.v[2];
    pair_force(si.pn2, sj.pn2, si.inv_n2, sj.inv_n2, delx, dely, delz, dvx, dvy, dvz, dwr,
               morris_part * mu, fx, fy, fz);
    if (beta > 0.0) {
      const double rsq = delx * delx + dely * dely + delz * delz;
      const double fc = central_viscous_factor(si.inv_n2, sj.inv_n2, delx, dely, delz, dvx, dvy,
                                               dvz, rsq, dwr, beta * mu);
      fx += fc * delx;
      fy += fc * dely;
      fz += fc * delz;
    }
    fxi += fx;
    fyi += fy;
    fzi += fz;
    if (NEWTON || j < nlocal) {
      f[j].x -= fx;
      f[j].y -= fy;
      f[j].z -= fz;
    }
    if (TALLY) ev_tally_xyz(i, j, nlocal, NEWTON, 0.0, 0.0, fx, fy, fz, delx, dely, delz);
  };

  // fluid atoms over their lists: nothing of j's kind is needed
  for (int ii = iifrom; ii < iito; ii++) {
    const int i = ilist[ii];
    const int itype = type[i];
    if (kindt[itype] != FLUID) continue;
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
#if SUSP_HAVE_AVX2
    if (!TALLY && simd) {
      force_row_avx2<NEWTON, UNIFORM_MU, TRANSPORT>(i, jlist, jnum, f, &f[i].x, ft);
      continue;
    }
#endif
    const AtomState si = st[i];
    const double *mu_i = mu_ij[itype];
    double fxi = 0.0, fyi = 0.0, fzi = 0.0;
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const AtomState &sj = st[j];
      const double delx = si.x[0] - sj.x[0];
      const double dely = si.x[1] - sj.x[1];
      const double delz = si.x[2] - sj.x[2];
      const double rsq = delx * delx + dely * dely + delz * delz;
      if (rsq >= cutsq_one) continue;
      const double dwr = kernel_dw_over_r(rsq, inv_r, dwr_norm);
      apply(i, j, si, sj, delx, dely, delz, dwr, UNIFORM_MU ? mu_fluid : mu_i[type[j]], fxi,
            fyi, fzi);
      if (TRANSPORT)
        transport_pair(i, j, true, kindt[type[j]] == FLUID, si, sj, delx, dely, delz, dwr);
    }
    f[i].x += fxi;
    f[i].y += fyi;
    f[i].z += fzi;
  }

  // solid atoms: only their fluid neighbours, found in the density pass
  for (int k = 0; k < solidp.n; k++) {
    const int i = solidp.data[k].s, j = solidp.data[k].f;
    const AtomState &si = st[i], &sj = st[j];
    const double delx = si.x[0] - sj.x[0];
    const double dely = si.x[1] - sj.x[1];
    const double delz = si.x[2] - sj.x[2];
    const double rsq = delx * delx + dely * dely + delz * delz;
    double fxi = 0.0, fyi = 0.0, fzi = 0.0;
    const double dwr = kernel_dw_over_r(rsq, inv_r, dwr_norm);
    apply(i, j, si, sj, delx, dely, delz, dwr, mu_ij[type[i]][type[j]], fxi, fyi, fzi);
    if (TRANSPORT) transport_pair(i, j, false, true, si, sj, delx, dely, delz, dwr);
    f[i].x += fxi;
    f[i].y += fyi;
    f[i].z += fzi;
  }

  // rigid yes: two atoms of one body, the Morris part of the viscous term with the atoms' own
  // (rigid) velocities (its central part: none, central forces inside a body add up to no
  // force and no torque)
  const auto *_noalias const v = (const dbl3 *) atom->v[0];
  const double mu_couple = morris_part * mu_default;
  for (int k = 0; k < (morris_part > 0.0 ? bodyp.n : 0); k++) {
    const int i = bodyp.data[k].s, j = bodyp.data[k].f;
    const AtomState &si = st[i], &sj = st[j];
    const double delx = si.x[0] - sj.x[0];
    const double dely = si.x[1] - sj.x[1];
    const double delz = si.x[2] - sj.x[2];
    const double rsq = delx * delx + dely * dely + delz * delz;
    const double fvisc = body_couple_factor(si.inv_n2, sj.inv_n2,
                                            kernel_dw_over_r(rsq, inv_r, dwr_norm), mu_couple);
    const double fx = fvisc * (v[i].x - v[j].x);
    const double fy = fvisc * (v[i].y - v[j].y);
    const double fz = fvisc * (v[i].z - v[j].z);
    f[i].x += fx;
    f[i].y += fy;
    f[i].z += fz;
    if (NEWTON || j < nlocal) {
      f[j].x -= fx;
      f[j].y -= fy;
      f[j].z -= fz;
    }
    if (TALLY) ev_tally_xyz(i, j, nlocal, NEWTON, 0.0, 0.0, fx, fy, fz, delx, dely, delz);
  }
}

/* ---------------------------------------------------------------------- */

void PairSPHAdami::grow_peratom()
{
  if (atom->nmax <= nmax) return;
  nmax = atom->nmax;
  memory->destroy(ndens);
  memory->destroy(press);
  memory->destroy(nsolid);
  memory->destroy(solid_row);
  memory->destroy(solid);
  free(state);
  memory->create(ndens, nmax, "sph/adami:ndens");
  memory->create(nsolid, nmax, "sph/adami:nsolid");
  memory->create(press, nmax, "sph/adami:press");
  memory->create(solid_row, nmax, "sph/adami:solid_row");
  memory->create(solid, nmax, "sph/adami:solid");
  state = (AtomState *) aligned_alloc(alignof(AtomState), (size_t) nmax * sizeof(AtomState));
  if (!state) error->one(FLERR, "Pair style sph/adami: out of memory for {} atoms", nmax);
  rows_build = -1;
}

/* ----------------------------------------------------------------------
   the transport force's rows (transport p_b > 0 only), as many as the other fields
------------------------------------------------------------------------- */

void PairSPHAdami::grow_transport()
{
  if (!(transport_p > 0.0) || ntrans >= nmax) return;
  memory->destroy(ftrans);
  ntrans = nmax;
  memory->create(ftrans, ntrans, 3, "sph/adami:ftrans");
}

/* ----------------------------------------------------------------------
   the number of solid rows, the index made anew only when the neighbour list was built
   since (atoms are exchanged, sorted and ghosts made only then); it was a serial pass over
   all atoms every step
------------------------------------------------------------------------- */

int PairSPHAdami::solid_rows(int nall)
{
  if (neighbor->ncalls != rows_build || nall != rows_nall) {
    rows_count = index_solid_rows(nall);
    rows_build = neighbor->ncalls;
    rows_nall = nall;
  }
  return rows_count;
}

/* ----------------------------------------------------------------------
   a row of sums for every solid atom among the first nall (local and ghost; owned atoms'
   rows first); returns the number of rows. Rows grow by a quarter beyond the need, so that
   a count that changes a little from step to step does not reallocate.
------------------------------------------------------------------------- */

int PairSPHAdami::index_solid_rows(int nall)
{
  const int *type = atom->type;
  int rows = 0;
  auto index = [&](int from, int to) {
    for (int i = from; i < to; i++) solid_row[i] = (kind[type[i]] == SOLID) ? rows++ : -1;
  };
  index(0, atom->nlocal);
  rows_local = rows;
  index(atom->nlocal, nall);
  const int ncol = rigid ? NSUM : NSUM_ADAMI;
  if (rows > maxrows || ncol != nsum) {
    memory->destroy(sums);
    nsum = ncol;
    maxrows = std::max(rows + rows / 4, maxrows);
    memory->create(sums, std::max(maxrows, 1), nsum, "sph/adami:sums");
  }
  return rows;
}

/* ----------------------------------------------------------------------
   per-thread accumulators for nt threads (none for one)
------------------------------------------------------------------------- */

void PairSPHAdami::grow_thread_arrays(int nt)
{
  if ((int) sf_pairs.size() < nt) {
    sf_pairs.resize(nt);
    solid_pairs.resize(nt);
    body_pairs.resize(nt);
  }
  ndens_thr.grow(nt, nmax);
  force_thr.grow(nt, nmax);
  if (transport_p > 0.0) trans_thr.grow(nt, nmax);
}

/* ---------------------------------------------------------------------- */

void PairSPHAdami::init_style()
{
  PairSPHAdamiBase::init_style();
  split_build = rows_build = -1;    // types or their kinds may have changed
  simd = simd_request && cpu_has_avx2() && visc_beta == 0.0;    // AVX2 rows: Morris term
  simd_extract = simd;
  neighbor->add_request(this);
}

/* ---------------------------------------------------------------------- */

int PairSPHAdami::pack_forward_comm(int n, int *list, double *buf, int /*pbc_flag*/,
                                    int * /*pbc*/)
{
  // fixed sizes per atom (1 or 4): the threads of the /omp variant share the copying
  const int nt = comm_threads(n);
  if (comm_stage == COMM_DENSITY) {
#if defined(_OPENMP)
#pragma omp parallel for num_threads(nt) schedule(static)
#endif
    for (int k = 0; k < n; k++) buf[k] = ndens[list[k]];
    return n;
  }
#if defined(_OPENMP)
#pragma omp parallel for num_threads(nt) schedule(static)
#endif
  for (int k = 0; k < n; k++) {
    const int j = list[k];
    double *b = buf + 4 * k;
    b[0] = press[j];
    b[1] = state[j].v[0];
    b[2] = state[j].v[1];
    b[3] = state[j].v[2];
  }
  return 4 * n;
}

void PairSPHAdami::unpack_forward_comm(int n, int first, double *buf)
{
  const int nt = comm_threads(n);
  if (comm_stage == COMM_DENSITY) {
#if defined(_OPENMP)
#pragma omp parallel for num_threads(nt) schedule(static)
#endif
    for (int k = 0; k < n; k++) ndens[first + k] = buf[k];
    return;
  }
  const int *type = atom->type;
#if defined(_OPENMP)
#pragma omp parallel for num_threads(nt) schedule(static)
#endif
  for (int k = 0; k < n; k++) {
    const int i = first + k;
    if (kind[type[i]] != SOLID) continue;
    const double *b = buf + 4 * k;
    press[i] = b[0];
    state[i].v[0] = b[1];
    state[i].v[1] = b[2];
    state[i].v[2] = b[3];
    state[i].pn2 = press[i] * state[i].inv_n2;
  }
}

int PairSPHAdami::pack_reverse_comm(int n, int first, double *buf)
{
  if (comm_stage == COMM_TRANSPORT) {
    for (int k = 0; k < n; k++)
      for (int c = 0; c < 3; c++) buf[3 * k + c] = ftrans[first + k][c];
    return 3 * n;
  }
  if (comm_stage == COMM_DENSITY) {
    const int nt = comm_threads(n);
#if defined(_OPENMP)
#pragma omp parallel for num_threads(nt) schedule(static)
#endif
    for (int k = 0; k < n; k++) buf[k] = ndens[first + k];
    return n;
  }
  // solid: the Adami sums (and the rigid fit); fluid: the solid neighbours' share, on the
  // steps that compute it
  int m = 0;
  const int last = first + n;
  for (int i = first; i < last; i++) {
    if (solid_row[i] >= 0)
      for (int k = 0; k < nsum; k++) buf[m++] = sums[solid_row[i]][k];
    else if (fraction_now)
      buf[m++] = nsolid[i];
  }
  return m;
}

void PairSPHAdami::unpack_reverse_comm(int n, int *list, double *buf)
{
  if (comm_stage == COMM_TRANSPORT) {
    for (int k = 0; k < n; k++)
      for (int c = 0; c < 3; c++) ftrans[list[k]][c] += buf[3 * k + c];
    return;
  }
  if (comm_stage == COMM_DENSITY) {
    // an atom is in one swap's list once: the threads add to different atoms
    const int nt = comm_threads(n);
#if defined(_OPENMP)
#pragma omp parallel for num_threads(nt) schedule(static)
#endif
    for (int k = 0; k < n; k++) ndens[list[k]] += buf[k];
    return;
  }
  int m = 0;
  for (int k = 0; k < n; k++) {
    const int j = list[k];
    if (solid_row[j] >= 0)
      for (int c = 0; c < nsum; c++) sums[solid_row[j]][c] += buf[m++];
    else if (fraction_now)
      nsolid[j] += buf[m++];
  }
}

/* ---------------------------------------------------------------------- */

void *PairSPHAdami::extract(const char *name, int &dim)
{
  dim = 0;
  if (strcmp(name, "simd") == 0) return (void *) &simd_extract;    // 1: AVX2 loops in use
  return PairSPHAdamiBase::extract(name, dim);
}

/* ----------------------------------------------------------------------
   per-atom fields for fix pair: number_density, density, pressure
------------------------------------------------------------------------- */

void *PairSPHAdami::extract_peratom(const char *name, int &ncol)
{
  ncol = 0;
  if (strcmp(name, "number_density") == 0) return (void *) ndens;
  // the transport velocity's background-pressure force F~ (fluid atoms; 0 for solids),
  // for fix sph/adami/transport; only with transport p_b > 0
  if (strcmp(name, "transport_force") == 0) {
    ncol = 3;    // also before the first compute: fix pair counts its columns then
    return (transport_p > 0.0) ? (void *) ftrans : nullptr;
  }
  if (strcmp(name, "pressure") == 0) return (void *) press;
  const bool want_fraction = strcmp(name, "solid_fraction") == 0;
  if (!want_fraction && strcmp(name, "density") != 0) return nullptr;
  // density and solid fraction share one array, valid until the next request (fix pair
  // copies each field as it gets it); nothing before the first compute
  if (!ndens) return nullptr;
  const int nlocal = atom->nlocal;
  if (noutput < nlocal) {
    memory->destroy(output);
    noutput = nmax;
    memory->create(output, noutput, "sph/adami:output");
  }
  if (want_fraction) {
    // sum of W over the solid neighbours / sum over all (self included): 1/2 at a flat
    // wall's surface, 0.63 for a particle on a site of a solid's outermost layer
    for (int i = 0; i < nlocal; i++) output[i] = nsolid[i] / ndens[i];
  } else {
    const int *type = atom->type;
    const double *mass = atom->mass;
    const double *rmass = atom->rmass;
    for (int i = 0; i < nlocal; i++) output[i] = (rmass ? rmass[i] : mass[type[i]]) * ndens[i];
  }
  return (void *) output;
}

/* ---------------------------------------------------------------------- */

double PairSPHAdami::memory_usage()
{
  double bytes = Pair::memory_usage();
  bytes += (double) nmax * (3 * sizeof(double) + sizeof(int) + 1 + sizeof(AtomState));
  bytes += (double) noutput * sizeof(double) + (double) maxrows * nsum * sizeof(double);
  bytes += ndens_thr.bytes() + force_thr.bytes() + sums_thr.bytes() + trans_thr.bytes();
  bytes += (double) ntrans * 3 * sizeof(double);
  for (const auto *buffers : {&sf_pairs, &solid_pairs, &body_pairs})
    for (const auto &b : *buffers) bytes += (double) b.data.capacity() * sizeof(KernelPair);
  return bytes;
}
