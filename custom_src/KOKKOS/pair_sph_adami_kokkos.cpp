/* ----------------------------------------------------------------------
   lammps-susp: pair style sph/adami/kk (KOKKOS); see pair_sph_adami_kokkos.h for the passes
   and sph_adami_model.h for the formulas
------------------------------------------------------------------------- */

#include "pair_sph_adami_kokkos.h"

#include "atom_kokkos.h"
#include "atom_masks.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "kokkos.h"
#include "memory_kokkos.h"
#include "neigh_list_kokkos.h"
#include "neigh_request.h"
#include "neighbor.h"

#include <cstring>

using namespace LAMMPS_NS;
using namespace SPHAdamiModel;

/* ---------------------------------------------------------------------- */

template <class DeviceType>
PairSPHAdamiKokkos<DeviceType>::PairSPHAdamiKokkos(LAMMPS *lmp) :
    PairSPHAdamiBase(lmp), comm_stage(COMM_DENSITY), use_rmass(0), use_molecule(0), nmax(0),
    h_ftrans(nullptr), ntrans(0), transport_on(0), inv_rho0(0.0), w_self(0.0), nlocal(0),
    nall(0), fraction_step(1), first_recv(0)
{
  respa_enable = 0;
  kokkosable = 1;
  reverse_comm_device = 1;
  atomKK = (AtomKokkos *) atom;
  execution_space = ExecutionSpaceFromDevice<DeviceType>::space;
  datamask_read = X_MASK | V_MASK | F_MASK | TYPE_MASK | RMASS_MASK | MOLECULE_MASK;
  datamask_modify = F_MASK;
  comm_forward = 4;
  comm_reverse = 0;
  // the full neighbour list gives every owned atom its whole force: no f.r virial
  no_virial_fdotr_compute = 1;
}

template <class DeviceType> PairSPHAdamiKokkos<DeviceType>::~PairSPHAdamiKokkos()
{
  if (copymode) return;
  memoryKK->destroy_kokkos(k_vatom, vatom);
  memoryKK->destroy_kokkos(k_ftrans, h_ftrans);
}

/* ---------------------------------------------------------------------- */

template <class DeviceType> void PairSPHAdamiKokkos<DeviceType>::init_style()
{
  PairSPHAdamiBase::init_style();
  if (atom->rmass_flag == 0) {
    atomKK->k_mass.modify_host();
    atomKK->k_mass.template sync<DeviceType>();
  }

  const int n = atom->ntypes + 1;
  k_kind = DAT::tdual_int_1d("sph/adami/kk:kind", n);
  k_mu = DAT::tdual_double_2d_lr("sph/adami/kk:mu", n, n);
  for (int t = 0; t < n; t++) k_kind.view_host()(t) = (t == 0) ? -1 : kind[t];
  k_kind.modify_host();

  // a full list whatever the package's neigh setting: every atom sums its own fields
  auto request = neighbor->add_request(this, NeighConst::REQ_FULL);
  request->set_kokkos_host(std::is_same_v<DeviceType, LMPHostType> &&
                           !std::is_same_v<DeviceType, LMPDeviceType>);
  request->set_kokkos_device(std::is_same_v<DeviceType, LMPDeviceType>);
}

template <class DeviceType> double PairSPHAdamiKokkos<DeviceType>::init_one(int i, int j)
{
  const double cutone = PairSPHAdamiBase::init_one(i, j);
  k_mu.view_host()(i, j) = k_mu.view_host()(j, i) = mu_ij[i][j];
  k_mu.modify_host();
  return cutone;
}

/* ---------------------------------------------------------------------- */

template <class DeviceType> void PairSPHAdamiKokkos<DeviceType>::grow_peratom()
{
  if (atom->nmax <= nmax) return;
  nmax = atom->nmax;
  k_ndens = DAT::tdual_double_1d("sph/adami/kk:ndens", nmax);
  k_press = DAT::tdual_double_1d("sph/adami/kk:press", nmax);
  k_nsolid = DAT::tdual_double_1d("sph/adami/kk:nsolid", nmax);
  k_pn2 = DAT::tdual_double_1d("sph/adami/kk:pn2", nmax);
  k_inv_n2 = DAT::tdual_double_1d("sph/adami/kk:inv_n2", nmax);
  k_vel = DAT::tdual_double_1d_3_lr("sph/adami/kk:vel", nmax);
  d_ndens = k_ndens.template view<DeviceType>();
  d_press = k_press.template view<DeviceType>();
  d_nsolid = k_nsolid.template view<DeviceType>();
  d_pn2 = k_pn2.template view<DeviceType>();
  d_inv_n2 = k_inv_n2.template view<DeviceType>();
  d_vel = k_vel.template view<DeviceType>();
}

/* ----------------------------------------------------------------------
   the transport force's rows (transport p_b > 0 only), as many as the other fields
------------------------------------------------------------------------- */

template <class DeviceType> void PairSPHAdamiKokkos<DeviceType>::grow_transport()
{
  if (!(transport_p > 0.0) || ntrans >= nmax) return;
  memoryKK->destroy_kokkos(k_ftrans, h_ftrans);
  ntrans = nmax;
  memoryKK->create_kokkos(k_ftrans, h_ftrans, ntrans, 3, "sph/adami/kk:ftrans");
  d_ftrans = k_ftrans.template view<DeviceType>();
}

/* ---------------------------------------------------------------------- */

template <class DeviceType> void PairSPHAdamiKokkos<DeviceType>::compute(int eflag_in, int vflag_in)
{
  ev_init(eflag_in, vflag_in, 0);
  if (vflag_atom) {
    memoryKK->destroy_kokkos(k_vatom, vatom);
    memoryKK->create_kokkos(k_vatom, vatom, maxvatom, "sph/adami/kk:vatom");
    d_vatom = k_vatom.template view<DeviceType>();
  }

  atomKK->sync(execution_space, datamask_read);
  atomKK->modified(execution_space, datamask_modify);
  grow_peratom();
  grow_transport();
  transport_on = transport_p > 0.0;
  k_kind.template sync<DeviceType>();
  k_mu.template sync<DeviceType>();

  x = atomKK->k_x.template view<DeviceType>();
  v = atomKK->k_v.template view<DeviceType>();
  f = atomKK->k_f.template view<DeviceType>();
  type = atomKK->k_type.template view<DeviceType>();
  use_rmass = atom->rmass_flag;
  if (use_rmass)
    rmass = atomKK->k_rmass.template view<DeviceType>();
  else
    mass = atomKK->k_mass.template view<DeviceType>();
  use_molecule = rigid && atom->molecule_flag;
  if (use_molecule) molecule = atomKK->k_molecule.template view<DeviceType>();
  d_kind = k_kind.template view<DeviceType>();
  d_mu = k_mu.template view<DeviceType>();

  auto *k_list = static_cast<NeighListKokkos<DeviceType> *>(list);
  d_neighbors = k_list->d_neighbors;
  d_ilist = k_list->d_ilist;
  d_numneigh = k_list->d_numneigh;
  const int inum = list->inum;
  nlocal = atom->nlocal;
  nall = nlocal + atom->nghost;
  inv_rho0 = 1.0 / rho0;
  w_self = kernel.w_norm;
  fraction_step = fraction_wanted();

  copymode = 1;

  Kokkos::parallel_for(Kokkos::RangePolicy<DeviceType, TagSPHAdamiDensity>(0, inum), *this);
  k_ndens.template modify<DeviceType>();
  k_nsolid.template modify<DeviceType>();
  comm_stage = COMM_DENSITY;
  comm->forward_comm(this, 1);
  k_ndens.template sync<DeviceType>();

  Kokkos::parallel_for(Kokkos::RangePolicy<DeviceType, TagSPHAdamiState>(0, nall), *this);
  if (have_solid) {
    Kokkos::parallel_for(Kokkos::RangePolicy<DeviceType, TagSPHAdamiSolid>(0, inum), *this);
    k_press.template modify<DeviceType>();
    k_vel.template modify<DeviceType>();
    k_pn2.template modify<DeviceType>();
    comm_stage = COMM_SOLID_STATE;
    comm->forward_comm(this, 4);
    k_press.template sync<DeviceType>();
    k_vel.template sync<DeviceType>();
    k_pn2.template sync<DeviceType>();
  }
  k_press.template modify<DeviceType>();
  k_nsolid.template modify<DeviceType>();
  k_inv_n2.template modify<DeviceType>();

  EV_FLOAT ev;
  const bool vglobal = vflag_global, vper_atom = vflag_atom;
#define SUSP_FORCE(U, G, A)                                                                    \
  do {                                                                                         \
    if (G)                                                                                     \
      Kokkos::parallel_reduce(                                                                 \
          Kokkos::RangePolicy<DeviceType, TagSPHAdamiForce<U, G, A>>(0, inum), *this, ev);    \
    else                                                                                       \
      Kokkos::parallel_for(Kokkos::RangePolicy<DeviceType, TagSPHAdamiForce<U, G, A>>(0, inum), \
                           *this);                                                             \
  } while (0)
  if (uniform_mu) {
    if (vglobal && vper_atom) SUSP_FORCE(1, 1, 1);
    else if (vglobal) SUSP_FORCE(1, 1, 0);
    else if (vper_atom) SUSP_FORCE(1, 0, 1);
    else SUSP_FORCE(1, 0, 0);
  } else {
    if (vglobal && vper_atom) SUSP_FORCE(0, 1, 1);
    else if (vglobal) SUSP_FORCE(0, 1, 0);
    else if (vper_atom) SUSP_FORCE(0, 0, 1);
    else SUSP_FORCE(0, 0, 0);
  }
#undef SUSP_FORCE

  if (transport_on) k_ftrans.template modify<DeviceType>();
  if (vglobal)
    for (int k = 0; k < 6; k++) virial[k] += ev.v[k];
  if (vper_atom) {
    k_vatom.template modify<DeviceType>();
    k_vatom.sync_host();
  }
  copymode = 0;
}

/* ----------------------------------------------------------------------
   Density: n_i = W(0) + sum_j W_ij over the full list; for a fluid atom on the steps that
   want it, the solid neighbours' share of n_i (the solid atoms' share comes from the Solid
   pass)
------------------------------------------------------------------------- */

template <class DeviceType>
KOKKOS_INLINE_FUNCTION void PairSPHAdamiKokkos<DeviceType>::operator()(TagSPHAdamiDensity,
                                                                       const int &ii) const
{
  const int i = d_ilist(ii);
  const double xi = x(i, 0), yi = x(i, 1), zi = x(i, 2);
  const bool want_solid = fraction_step && d_kind(type(i)) == FLUID;
  const int jnum = d_numneigh(i);
  double n = 0.0, ns = 0.0;
  for (int jj = 0; jj < jnum; jj++) {
    const int j = d_neighbors(i, jj) & NEIGHMASK;
    const double dx = xi - x(j, 0), dy = yi - x(j, 1), dz = zi - x(j, 2);
    const double rsq = dx * dx + dy * dy + dz * dz;
    if (rsq >= kernel.cutsq) continue;
    const double w = kernel_w(rsq, kernel.inv_cut, kernel.w_norm);
    n += w;
    if (want_solid && d_kind(type(j)) == SOLID) ns += w;
  }
  d_ndens(i) = n + w_self;
  if (want_solid) d_nsolid(i) = ns;
}

/* ----------------------------------------------------------------------
   State, owned and ghost atoms: 1/n^2; a fluid's pressure, p/n^2 and velocity
------------------------------------------------------------------------- */

template <class DeviceType>
KOKKOS_INLINE_FUNCTION void PairSPHAdamiKokkos<DeviceType>::operator()(TagSPHAdamiState,
                                                                       const int &i) const
{
  const double n = d_ndens(i);
  const double inv_n2 = 1.0 / (n * n);
  d_inv_n2(i) = inv_n2;
  const int itype = type(i);
  if (d_kind(itype) != FLUID) return;
  const double m = use_rmass ? rmass(i) : mass(itype);
  const double p = tait_pressure(m * n * inv_rho0, tait_b, p0);
  d_press(i) = p;
  d_pn2(i) = p * inv_n2;
  d_vel(i, 0) = v(i, 0);
  d_vel(i, 1) = v(i, 1);
  d_vel(i, 2) = v(i, 2);
}

/* ----------------------------------------------------------------------
   Solid, owned solid atoms: Adami sums over the fluid neighbours, the rigid-motion fit over
   the atoms of the same body (rigid yes), then p*, v*
------------------------------------------------------------------------- */

template <class DeviceType>
KOKKOS_INLINE_FUNCTION void PairSPHAdamiKokkos<DeviceType>::operator()(TagSPHAdamiSolid,
                                                                       const int &ii) const
{
  const int i = d_ilist(ii);
  if (d_kind(type(i)) != SOLID) return;
  const double xi = x(i, 0), yi = x(i, 1), zi = x(i, 2);
  const double vi[3] = {v(i, 0), v(i, 1), v(i, 2)};
  const tagint imol = use_molecule ? molecule(i) : 0;
  double sum[NSUM];
  for (int c = 0; c < NSUM; c++) sum[c] = 0.0;
  const int jnum = d_numneigh(i);
  for (int jj = 0; jj < jnum; jj++) {
    const int j = d_neighbors(i, jj) & NEIGHMASK;
    const double dx = xi - x(j, 0), dy = yi - x(j, 1), dz = zi - x(j, 2);
    const double rsq = dx * dx + dy * dy + dz * dz;
    if (rsq >= kernel.cutsq) continue;
    const int jtype = type(j);
    const double w = kernel_w(rsq, kernel.inv_cut, kernel.w_norm);
    if (d_kind(jtype) == FLUID) {
      const double rho_j = (use_rmass ? rmass(j) : mass(jtype)) * d_ndens(j);
      adami_add(sum, w, d_press(j), v(j, 0), v(j, 1), v(j, 2), rho_j, dx, dy, dz);
    } else if (imol != 0 && molecule(j) == imol) {
      const double d[3] = {-dx, -dy, -dz};
      const double dv[3] = {v(j, 0) - vi[0], v(j, 1) - vi[1], v(j, 2) - vi[2]};
      double m[9];
      rigid_fit_terms(w, d, dv, m);
      for (int c = 0; c < 9; c++) sum[FIT_M + c] += m[c];
    }
  }
  d_nsolid(i) = d_ndens(i) - sum[SUM_W];
  double p_star, vx, vy, vz;
  adami_state(sum, vi[0], vi[1], vi[2], gravity[0], gravity[1], gravity[2], p0, imol != 0,
              p_star, vx, vy, vz);
  d_press(i) = p_star;
  d_pn2(i) = p_star * d_inv_n2(i);
  d_vel(i, 0) = vx;
  d_vel(i, 1) = vy;
  d_vel(i, 2) = vz;
}

/* ----------------------------------------------------------------------
   Force on owned atom i from its neighbours: a fluid i from every neighbour, a solid i from
   its fluid neighbours and (rigid yes) the viscous couples of its own body's atoms
------------------------------------------------------------------------- */

template <class DeviceType>
template <int UNIFORM_MU, int VFLAG_GLOBAL, int VFLAG_ATOM>
KOKKOS_INLINE_FUNCTION void PairSPHAdamiKokkos<DeviceType>::operator()(
    TagSPHAdamiForce<UNIFORM_MU, VFLAG_GLOBAL, VFLAG_ATOM>, const int &ii, EV_FLOAT &ev) const
{
  const int i = d_ilist(ii);
  const int itype = type(i);
  const bool solid_i = d_kind(itype) == SOLID;
  const tagint imol = (solid_i && use_molecule) ? molecule(i) : 0;
  const double xi = x(i, 0), yi = x(i, 1), zi = x(i, 2);
  const double pn2_i = d_pn2(i), inv_n2_i = d_inv_n2(i);
  const double vxi = d_vel(i, 0), vyi = d_vel(i, 1), vzi = d_vel(i, 2);
  double fxi = 0.0, fyi = 0.0, fzi = 0.0;
  double txi = 0.0, tyi = 0.0, tzi = 0.0;    // transport force (fluid i)
  double vir[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  const int jnum = d_numneigh(i);
  for (int jj = 0; jj < jnum; jj++) {
    const int j = d_neighbors(i, jj) & NEIGHMASK;
    const double delx = xi - x(j, 0), dely = yi - x(j, 1), delz = zi - x(j, 2);
    const double rsq = delx * delx + dely * dely + delz * delz;
    if (rsq >= kernel.cutsq) continue;
    const int jtype = type(j);
    double fx, fy, fz;
    const double dwr = kernel_dw_over_r(rsq, kernel.inv_cut, kernel.dwr_norm);
    if (!solid_i || d_kind(jtype) == FLUID) {
      const double mu = UNIFORM_MU ? mu_uniform : d_mu(itype, jtype);
      const double dvx = vxi - d_vel(j, 0), dvy = vyi - d_vel(j, 1), dvz = vzi - d_vel(j, 2);
      pair_force(pn2_i, d_pn2(j), inv_n2_i, d_inv_n2(j), delx, dely, delz, dvx, dvy, dvz, dwr,
                 (1.0 - visc_beta) * mu, fx, fy, fz);
      if (visc_beta > 0.0) {    // viscous central or mixed: beta of the central form
        const double fc = central_viscous_factor(inv_n2_i, d_inv_n2(j), delx, dely, delz, dvx,
                                                 dvy, dvz, rsq, dwr, visc_beta * mu);
        fx += fc * delx;
        fy += fc * dely;
        fz += fc * delz;
      }
      if (transport_on && !solid_i) {
        const double t = transport_factor(inv_n2_i, d_inv_n2(j), dwr, transport_p);
        txi += t * delx;
        tyi += t * dely;
        tzi += t * delz;
      }
    } else if (imol != 0 && molecule(j) == imol && visc_beta < 1.0) {
      // the Morris part's couple (the central part's forces inside a body cancel)
      const double fvisc =
          body_couple_factor(inv_n2_i, d_inv_n2(j), dwr, (1.0 - visc_beta) * mu_default);
      fx = fvisc * (v(i, 0) - v(j, 0));
      fy = fvisc * (v(i, 1) - v(j, 1));
      fz = fvisc * (v(i, 2) - v(j, 2));
    } else {
      continue;
    }
    fxi += fx;
    fyi += fy;
    fzi += fz;
    if (VFLAG_GLOBAL || VFLAG_ATOM) {
      // half of the pair's virial: its partner adds the other half
      vir[0] += 0.5 * delx * fx;
      vir[1] += 0.5 * dely * fy;
      vir[2] += 0.5 * delz * fz;
      vir[3] += 0.5 * delx * fy;
      vir[4] += 0.5 * delx * fz;
      vir[5] += 0.5 * dely * fz;
    }
  }
  f(i, 0) += fxi;
  f(i, 1) += fyi;
  f(i, 2) += fzi;
  if (transport_on) {
    d_ftrans(i, 0) = txi;
    d_ftrans(i, 1) = tyi;
    d_ftrans(i, 2) = tzi;
  }
  if (VFLAG_GLOBAL)
    for (int k = 0; k < 6; k++) ev.v[k] += vir[k];
  if (VFLAG_ATOM)
    for (int k = 0; k < 6; k++) d_vatom(i, k) += vir[k];
}

template <class DeviceType>
template <int UNIFORM_MU, int VFLAG_GLOBAL, int VFLAG_ATOM>
KOKKOS_INLINE_FUNCTION void PairSPHAdamiKokkos<DeviceType>::operator()(
    TagSPHAdamiForce<UNIFORM_MU, VFLAG_GLOBAL, VFLAG_ATOM> tag, const int &ii) const
{
  EV_FLOAT ev;
  this->operator()(tag, ii, ev);
}

/* ----------------------------------------------------------------------
   forward communication on the device: n of every ghost, then p* and v* of solid ghosts
------------------------------------------------------------------------- */

template <class DeviceType>
int PairSPHAdamiKokkos<DeviceType>::pack_forward_comm_kokkos(int n, DAT::tdual_int_1d k_sendlist,
                                                             DAT::tdual_double_1d &buf,
                                                             int /*pbc_flag*/, int * /*pbc*/)
{
  d_sendlist = k_sendlist.template view<DeviceType>();
  v_buf = buf.template view<DeviceType>();
  if (comm_stage == COMM_DENSITY) {
    Kokkos::parallel_for(Kokkos::RangePolicy<DeviceType, TagSPHAdamiPackDensity>(0, n), *this);
    return n;
  }
  Kokkos::parallel_for(Kokkos::RangePolicy<DeviceType, TagSPHAdamiPackSolidState>(0, n), *this);
  return 4 * n;
}

template <class DeviceType>
void PairSPHAdamiKokkos<DeviceType>::unpack_forward_comm_kokkos(int n, int first,
                                                                DAT::tdual_double_1d &buf)
{
  first_recv = first;
  v_buf = buf.template view<DeviceType>();
  if (comm_stage == COMM_DENSITY)
    Kokkos::parallel_for(Kokkos::RangePolicy<DeviceType, TagSPHAdamiUnpackDensity>(0, n), *this);
  else
    Kokkos::parallel_for(Kokkos::RangePolicy<DeviceType, TagSPHAdamiUnpackSolidState>(0, n),
                         *this);
}

template <class DeviceType>
KOKKOS_INLINE_FUNCTION void PairSPHAdamiKokkos<DeviceType>::operator()(TagSPHAdamiPackDensity,
                                                                       const int &k) const
{
  v_buf(k) = d_ndens(d_sendlist(k));
}

template <class DeviceType>
KOKKOS_INLINE_FUNCTION void PairSPHAdamiKokkos<DeviceType>::operator()(TagSPHAdamiUnpackDensity,
                                                                       const int &k) const
{
  d_ndens(first_recv + k) = v_buf(k);
}

template <class DeviceType>
KOKKOS_INLINE_FUNCTION void PairSPHAdamiKokkos<DeviceType>::operator()(TagSPHAdamiPackSolidState,
                                                                       const int &k) const
{
  const int j = d_sendlist(k);
  v_buf(4 * k) = d_press(j);
  v_buf(4 * k + 1) = d_vel(j, 0);
  v_buf(4 * k + 2) = d_vel(j, 1);
  v_buf(4 * k + 3) = d_vel(j, 2);
}

template <class DeviceType>
KOKKOS_INLINE_FUNCTION void
PairSPHAdamiKokkos<DeviceType>::operator()(TagSPHAdamiUnpackSolidState, const int &k) const
{
  const int i = first_recv + k;
  if (d_kind(type(i)) != SOLID) return;
  d_press(i) = v_buf(4 * k);
  d_vel(i, 0) = v_buf(4 * k + 1);
  d_vel(i, 1) = v_buf(4 * k + 2);
  d_vel(i, 2) = v_buf(4 * k + 3);
  d_pn2(i) = d_press(i) * d_inv_n2(i);
}

/* ----------------------------------------------------------------------
   forward communication on the host (host execution space, or 'comm host'): the same
   values through the host copies of the fields
------------------------------------------------------------------------- */

template <class DeviceType>
int PairSPHAdamiKokkos<DeviceType>::pack_forward_comm(int n, int *list, double *buf,
                                                      int /*pbc_flag*/, int * /*pbc*/)
{
  if (comm_stage == COMM_DENSITY) {
    k_ndens.sync_host();
    auto h_ndens = k_ndens.view_host();
    for (int k = 0; k < n; k++) buf[k] = h_ndens(list[k]);
    return n;
  }
  k_press.sync_host();
  k_vel.sync_host();
  auto h_press = k_press.view_host();
  auto h_vel = k_vel.view_host();
  for (int k = 0; k < n; k++) {
    const int j = list[k];
    buf[4 * k] = h_press(j);
    buf[4 * k + 1] = h_vel(j, 0);
    buf[4 * k + 2] = h_vel(j, 1);
    buf[4 * k + 3] = h_vel(j, 2);
  }
  return 4 * n;
}

template <class DeviceType>
void PairSPHAdamiKokkos<DeviceType>::unpack_forward_comm(int n, int first, double *buf)
{
  if (comm_stage == COMM_DENSITY) {
    k_ndens.sync_host();
    auto h_ndens = k_ndens.view_host();
    for (int k = 0; k < n; k++) h_ndens(first + k) = buf[k];
    k_ndens.modify_host();
    return;
  }
  k_press.sync_host();
  k_vel.sync_host();
  k_pn2.sync_host();
  k_inv_n2.sync_host();
  atomKK->k_type.sync_host();
  auto h_press = k_press.view_host();
  auto h_vel = k_vel.view_host();
  auto h_pn2 = k_pn2.view_host();
  auto h_inv_n2 = k_inv_n2.view_host();
  auto h_type = atomKK->k_type.view_host();
  for (int k = 0; k < n; k++) {
    const int i = first + k;
    if (kind[h_type(i)] != SOLID) continue;
    h_press(i) = buf[4 * k];
    h_vel(i, 0) = buf[4 * k + 1];
    h_vel(i, 1) = buf[4 * k + 2];
    h_vel(i, 2) = buf[4 * k + 3];
    h_pn2(i) = h_press(i) * h_inv_n2(i);
  }
  k_press.modify_host();
  k_vel.modify_host();
  k_pn2.modify_host();
}

/* ----------------------------------------------------------------------
   per-atom fields for fix pair or compute sph/adami/atom, on the host: number_density,
   pressure, density, solid_fraction (the last two valid until the next request)
------------------------------------------------------------------------- */

template <class DeviceType>
void *PairSPHAdamiKokkos<DeviceType>::extract_peratom(const char *name, int &ncol)
{
  ncol = 0;
  if (strcmp(name, "transport_force") == 0) {
    ncol = 3;    // also before the first compute: fix pair counts its columns then
    if (!(transport_p > 0.0) || ntrans == 0) return nullptr;
    k_ftrans.sync_host();
    return (void *) h_ftrans;
  }
  if (nmax == 0) return nullptr;    // before the first compute
  if (strcmp(name, "number_density") == 0) {
    k_ndens.sync_host();
    return (void *) k_ndens.view_host().data();
  }
  if (strcmp(name, "pressure") == 0) {
    k_press.sync_host();
    return (void *) k_press.view_host().data();
  }
  const bool want_fraction = strcmp(name, "solid_fraction") == 0;
  if (!want_fraction && strcmp(name, "density") != 0) return nullptr;
  const int n = atom->nlocal;
  if ((int) h_output.extent(0) < n) h_output = HAT::t_double_1d("sph/adami/kk:output", nmax);
  k_ndens.sync_host();
  auto h_ndens = k_ndens.view_host();
  if (want_fraction) {
    k_nsolid.sync_host();
    auto h_nsolid = k_nsolid.view_host();
    for (int i = 0; i < n; i++) h_output(i) = h_nsolid(i) / h_ndens(i);
  } else {
    const int *htype = atom->type;
    const double *hmass = atom->mass;
    const double *hrmass = atom->rmass;
    atomKK->sync(Host, TYPE_MASK | RMASS_MASK);
    for (int i = 0; i < n; i++)
      h_output(i) = (hrmass ? hrmass[i] : hmass[htype[i]]) * h_ndens(i);
  }
  return (void *) h_output.data();
}

/* ---------------------------------------------------------------------- */

template <class DeviceType> double PairSPHAdamiKokkos<DeviceType>::memory_usage()
{
  double bytes = Pair::memory_usage();
  bytes += (double) nmax * 8 * sizeof(double) + (double) h_output.extent(0) * sizeof(double);
  bytes += (double) ntrans * 3 * sizeof(double);
  return bytes;
}

namespace LAMMPS_NS {
template class PairSPHAdamiKokkos<LMPDeviceType>;
#ifdef LMP_KOKKOS_GPU
template class PairSPHAdamiKokkos<LMPHostType>;
#endif
}    // namespace LAMMPS_NS
