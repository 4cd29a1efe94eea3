/* ----------------------------------------------------------------------
   lammps-susp: pair style sph/adami

   Model (Kijanski, Krach & Steeb 2020, eqs. 8, 14-16; Adami, Hu & Adams 2012):

   kernel, Wendland C4, support R, q = r/R < 1:
     W(r)    =  495/(32 pi R^3) (1-q)^6 (1 + 6q + 35/3 q^2)
     dW/dr   = -495/(32 pi R^4) (56/3) q (1-q)^5 (1 + 5q)
   number density (all neighbours, self included):   n_i = sum_j W_ij
   Tait equation of state (gamma = 7), fluid:         p_i = rho0 c^2/7 ((m_i n_i/rho0)^7 - 1) + p0
   solid particle s, sums over fluid neighbours f:
     v*_s = 2 v_s - sum_f v_f W_sf / sum_f W_sf
     p*_s = (sum_f p_f W_sf + (g - a_s) . sum_f rho_f (x_s - x_f) W_sf) / sum_f W_sf
   force on i from j (not both solid), e_ij = (x_i - x_j)/r_ij:
     F_ij = -(p_i/n_i^2 + p_j/n_j^2) dW/dr e_ij
            + (1/n_i^2 + 1/n_j^2) mu_ij (v_i - v_j)/r_ij dW/dr,   F_ji = -F_ij
   with p*, v* in place of p, v for a solid j and mu_ij = 2 mu_i mu_j/(mu_i + mu_j)
   (mu of the fluid for a fluid-solid pair). Body forces m_i g come from a fix.
   Solid-solid pairs get no force. With "rigid yes", solid atoms with a non-zero molecule ID
   are rigid bodies, and two changes make the torque on a body right (see the manual page):
   (1) two atoms of one body get the viscous term with their own velocities,
         F_ij = (1/n_i^2 + 1/n_j^2) mu (v_i - v_j)/r_ij dW/dr,
       which sums to zero over the body but not its torque: the Morris form discretises the
       non-symmetric stress mu grad v, whose traction alone turns a sphere in shear at
       1.5 gamma_dot/2; the couple of that stress inside the body, -2 mu omega per volume,
       restores the torque of the symmetric stress, 8 pi mu a^3 (Omega - omega);
   (2) Adami's extrapolation uses the fluid velocity relative to the body's rigid motion,
         v*_s = 2 v_s - v~_s + omega_s x (x~_f - x_s),   x~_f = sum_f x_f W_sf / sum_f W_sf,
       with omega_s fitted to the velocities of the body's atoms around s (exact for rigid
       motion), so that fluid turning with the body exerts no viscous force on it.

   Passes per step, each over the half neighbour list or less:
     1. density: n_i, and the list of solid-fluid pairs with their W
        (reverse comm of n with newton_pair on; forward comm of n to ghosts)
     2. equation of state for every owned and ghost atom
     3. Adami sums over the cached solid-fluid pairs only
        (reverse comm of the sums with newton_pair on; forward comm of p*, v*)
     4. forces
------------------------------------------------------------------------- */

#include "pair_sph_adami.h"
#include "susp_utils.h"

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

static constexpr double MY_PI = 3.14159265358979323846;
// per solid atom: [0] sum W, [1] sum p W, [2..4] sum v W, [5..7] sum rho (xs-xf) W,
// [8..10] sum (xs-xf) W over fluid neighbours; [11..19] rigid-motion fit over atoms of the
// same body: M00 M01 M02 M11 M12 M22 (sum W (d.d I - d d^T)) and b (sum W d x (v_j - v_s))
static constexpr int NSUM = 20;
static constexpr int RIGID0 = 11;
static const char *const KEYWORDS[] = {"rho0",    "c",     "mu",    "cutoff", "p0",
                                       "gravity", "fluid", "solid", "rigid"};
static const char *const KEYWORD_LIST = "rho0, c, mu, cutoff, p0, gravity, fluid, solid, rigid";

static bool is_keyword(const char *s)
{
  for (const char *k : KEYWORDS)
    if (strcmp(s, k) == 0) return true;
  return false;
}

/* ---------------------------------------------------------------------- */

PairSPHAdami::PairSPHAdami(LAMMPS *lmp) :
    Pair(lmp), rho0(0.0), soundspeed(0.0), p0(0.0), mu_default(0.0), cut(0.0), tait_b(0.0),
    w_norm(0.0), dw_norm(0.0), inv_cut(0.0), kind(nullptr), mu_type(nullptr), mu_ij(nullptr),
    have_solid(0), rigid(0), nmax(0), ndens(nullptr), press(nullptr), pn2(nullptr), inv_n2(nullptr),
    vel(nullptr), adami(nullptr), density(nullptr), nsolid(nullptr), solid_fraction(nullptr),
    comm_stage(COMM_DENSITY)
{
  gravity[0] = gravity[1] = gravity[2] = 0.0;
  single_enable = 0;
  restartinfo = 0;
  manybody_flag = 1;
  comm_forward = 4;
  comm_reverse = NSUM;
}

/* ---------------------------------------------------------------------- */

PairSPHAdami::~PairSPHAdami()
{
  memory->destroy(ndens);
  memory->destroy(press);
  memory->destroy(pn2);
  memory->destroy(inv_n2);
  memory->destroy(vel);
  memory->destroy(adami);
  memory->destroy(density);
  memory->destroy(nsolid);
  memory->destroy(solid_fraction);
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
    memory->destroy(mu_ij);
    delete[] kind;
    delete[] mu_type;
  }
}

/* ---------------------------------------------------------------------- */

double PairSPHAdami::kernel_w(double r) const
{
  const double q = r * inv_cut;
  if (q >= 1.0) return 0.0;
  const double a = 1.0 - q;
  const double a2 = a * a;
  return w_norm * a2 * a2 * a2 * (1.0 + 6.0 * q + (35.0 / 3.0) * q * q);
}

double PairSPHAdami::kernel_dw(double r) const
{
  const double q = r * inv_cut;
  if (q >= 1.0) return 0.0;
  const double a = 1.0 - q;
  const double a2 = a * a;
  return dw_norm * q * a2 * a2 * a * (1.0 + 5.0 * q);
}

/* ---------------------------------------------------------------------- */

void PairSPHAdami::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  grow_peratom();

  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;

  density_pass();
  if (force->newton_pair) {
    comm_stage = COMM_DENSITY;
    comm->reverse_comm(this, 2);
  }
  const double w0 = w_norm;    // W(0)
  int *type = atom->type;
  for (int i = 0; i < nlocal; i++) {
    ndens[i] += w0;
    if (kind[type[i]] == SOLID) nsolid[i] += w0;
  }
  comm_stage = COMM_DENSITY;
  comm->forward_comm(this, 1);

  equation_of_state(0, nall);
  if (have_solid) adami_pass();
  force_pass(eflag, vflag);

  if (vflag_fdotr) virial_fdotr_compute();
}

/* ----------------------------------------------------------------------
   pass 1: n_i = sum_j W_ij over the half list (self term added later),
   and the solid-fluid pairs with their kernel value
------------------------------------------------------------------------- */

void PairSPHAdami::density_pass()
{
  double **x = atom->x;
  double **v = atom->v;
  int *type = atom->type;
  const tagint *molecule = (rigid && atom->molecule_flag) ? atom->molecule : nullptr;
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  const int newton_pair = force->newton_pair;
  const double cutsq_one = cut * cut;

  for (int i = 0; i < nall; i++) {
    ndens[i] = 0.0;
    nsolid[i] = 0.0;
    if (kind[type[i]] == SOLID)
      for (int k = 0; k < NSUM; k++) adami[i][k] = 0.0;
  }
  sf_pairs.clear();

  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;

  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const double xtmp = x[i][0], ytmp = x[i][1], ztmp = x[i][2];
    const int ikind = kind[type[i]];
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    double ni = 0.0, nsi = 0.0;

    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double delx = xtmp - x[j][0];
      const double dely = ytmp - x[j][1];
      const double delz = ztmp - x[j][2];
      const double rsq = delx * delx + dely * dely + delz * delz;
      if (rsq >= cutsq_one) continue;

      const double q = sqrt(rsq) * inv_cut;
      const double a = 1.0 - q;
      const double a2 = a * a;
      const double w = w_norm * a2 * a2 * a2 * (1.0 + 6.0 * q + (35.0 / 3.0) * q * q);

      ni += w;
      const int jkind = kind[type[j]];
      if (jkind == SOLID) nsi += w;
      if (newton_pair || j < nlocal) {
        ndens[j] += w;
        if (ikind == SOLID) nsolid[j] += w;
      }

      if (ikind != jkind) {
        if (ikind == SOLID)
          sf_pairs.push_back({i, j, w});
        else
          sf_pairs.push_back({j, i, w});
      } else if (molecule && ikind == SOLID && molecule[i] != 0 && molecule[j] == molecule[i]) {
        // rigid-motion fit: v_j - v_i = omega x (x_j - x_i) for atoms of one body
        const double d[3] = {-delx, -dely, -delz};
        const double dv[3] = {v[j][0] - v[i][0], v[j][1] - v[i][1], v[j][2] - v[i][2]};
        const double m[9] = {w * (rsq - d[0] * d[0]), -w * d[0] * d[1], -w * d[0] * d[2],
                             w * (rsq - d[1] * d[1]), -w * d[1] * d[2], w * (rsq - d[2] * d[2]),
                             w * (d[1] * dv[2] - d[2] * dv[1]), w * (d[2] * dv[0] - d[0] * dv[2]),
                             w * (d[0] * dv[1] - d[1] * dv[0])};
        double *si = adami[i] + RIGID0;
        for (int k = 0; k < 9; k++) si[k] += m[k];
        if (newton_pair || j < nlocal) {
          double *sj = adami[j] + RIGID0;
          for (int k = 0; k < 9; k++) sj[k] += m[k];
        }
      }
    }
    ndens[i] += ni;
    nsolid[i] += nsi;
  }
}

/* ----------------------------------------------------------------------
   pass 2: pressure and velocity of fluid atoms, 1/n^2 of every atom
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
    inv_n2[i] = 1.0 / (n * n);
    if (kind[type[i]] != FLUID) continue;
    const double m = rmass ? rmass[i] : mass[type[i]];
    const double ratio = m * n * inv_rho0;
    const double r2 = ratio * ratio;
    const double r7 = r2 * r2 * r2 * ratio;
    press[i] = tait_b * (r7 - 1.0) + p0;
    pn2[i] = press[i] * inv_n2[i];
    vel[i][0] = v[i][0];
    vel[i][1] = v[i][1];
    vel[i][2] = v[i][2];
  }
}

/* ----------------------------------------------------------------------
   pass 3: Adami sums over the solid-fluid pairs, then p*, v* of solid atoms
------------------------------------------------------------------------- */

void PairSPHAdami::adami_pass()
{
  double **x = atom->x;
  double **v = atom->v;
  int *type = atom->type;
  double *mass = atom->mass;
  double *rmass = atom->rmass;
  const int nlocal = atom->nlocal;
  const int newton_pair = force->newton_pair;

  for (const auto &pr : sf_pairs) {
    const int s = pr.s, f = pr.f;
    if (!newton_pair && s >= nlocal) continue;
    const double w = pr.w;
    const double rho_f = (rmass ? rmass[f] : mass[type[f]]) * ndens[f];
    const double rw = rho_f * w;
    double *sum = adami[s];
    sum[0] += w;
    sum[1] += press[f] * w;
    sum[2] += v[f][0] * w;
    sum[3] += v[f][1] * w;
    sum[4] += v[f][2] * w;
    const double dx = x[s][0] - x[f][0], dy = x[s][1] - x[f][1], dz = x[s][2] - x[f][2];
    sum[5] += dx * rw;
    sum[6] += dy * rw;
    sum[7] += dz * rw;
    sum[8] += dx * w;
    sum[9] += dy * w;
    sum[10] += dz * w;
  }

  if (newton_pair) {
    comm_stage = COMM_ADAMI_SUMS;
    comm->reverse_comm(this, NSUM);
  }
  const tagint *molecule = (rigid && atom->molecule_flag) ? atom->molecule : nullptr;

  for (int i = 0; i < nlocal; i++) {
    if (kind[type[i]] != SOLID) continue;
    const double *sum = adami[i];
    if (sum[0] > 0.0) {
      const double inv_w = 1.0 / sum[0];
      // a_s = 0: walls move at constant velocity
      press[i] = (sum[1] + gravity[0] * sum[5] + gravity[1] * sum[6] + gravity[2] * sum[7]) * inv_w;
      vel[i][0] = 2.0 * v[i][0] - sum[2] * inv_w;
      vel[i][1] = 2.0 * v[i][1] - sum[3] * inv_w;
      vel[i][2] = 2.0 * v[i][2] - sum[4] * inv_w;
      if (molecule && molecule[i] != 0) {
        // extrapolate relative to the body's rigid motion: + omega x (x~_f - x_s)
        double omega[3];
        rigid_rotation(sum + RIGID0, omega);
        const double ex = -sum[8] * inv_w, ey = -sum[9] * inv_w, ez = -sum[10] * inv_w;
        vel[i][0] += omega[1] * ez - omega[2] * ey;
        vel[i][1] += omega[2] * ex - omega[0] * ez;
        vel[i][2] += omega[0] * ey - omega[1] * ex;
      }
    } else {
      // no fluid neighbour: takes no part in any force
      press[i] = p0;
      vel[i][0] = v[i][0];
      vel[i][1] = v[i][1];
      vel[i][2] = v[i][2];
    }
    pn2[i] = press[i] * inv_n2[i];
  }

  comm_stage = COMM_SOLID_STATE;
  comm->forward_comm(this, 4);
}

/* ----------------------------------------------------------------------
   angular velocity from the rigid-motion fit M omega = b (M symmetric, packed);
   zero when the body's atoms around s do not determine it (e.g. all on one line)
------------------------------------------------------------------------- */

void PairSPHAdami::rigid_rotation(const double *fit, double *omega)
{
  const double a = fit[0], b = fit[1], c = fit[2], d = fit[3], e = fit[4], f = fit[5];
  const double c00 = d * f - e * e, c01 = c * e - b * f, c02 = b * e - c * d;
  const double c11 = a * f - c * c, c12 = b * c - a * e, c22 = a * d - b * b;
  const double det = a * c00 + b * c01 + c * c02;
  const double trace = a + d + f;
  omega[0] = omega[1] = omega[2] = 0.0;
  if (!(det > 1e-10 * trace * trace * trace)) return;
  const double *r = fit + 6;
  omega[0] = (c00 * r[0] + c01 * r[1] + c02 * r[2]) / det;
  omega[1] = (c01 * r[0] + c11 * r[1] + c12 * r[2]) / det;
  omega[2] = (c02 * r[0] + c12 * r[1] + c22 * r[2]) / det;
}

/* ----------------------------------------------------------------------
   pass 4: pressure and viscous forces, Newton's third law on every pair
------------------------------------------------------------------------- */

void PairSPHAdami::force_pass(int /*eflag*/, int /*vflag*/)
{
  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  int *type = atom->type;
  const tagint *molecule = (rigid && atom->molecule_flag) ? atom->molecule : nullptr;
  const int nlocal = atom->nlocal;
  const int newton_pair = force->newton_pair;
  const double cutsq_one = cut * cut;

  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;

  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const double xtmp = x[i][0], ytmp = x[i][1], ztmp = x[i][2];
    const double vxi = vel[i][0], vyi = vel[i][1], vzi = vel[i][2];
    const int itype = type[i];
    const int ikind = kind[itype];
    const double pn2_i = pn2[i];
    const double inv_n2_i = inv_n2[i];
    const double *mu_i = mu_ij[itype];
    const tagint imol = (molecule && ikind == SOLID) ? molecule[i] : 0;
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    double fxi = 0.0, fyi = 0.0, fzi = 0.0;

    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const int jtype = type[j];
      // solid-solid: no SPH force, except (rigid yes) the viscous couple inside a body
      const bool solid_pair = ikind & kind[jtype];
      if (solid_pair && (imol == 0 || molecule[j] != imol)) continue;

      const double delx = xtmp - x[j][0];
      const double dely = ytmp - x[j][1];
      const double delz = ztmp - x[j][2];
      const double rsq = delx * delx + dely * dely + delz * delz;
      if (rsq >= cutsq_one) continue;

      const double r = sqrt(rsq);
      const double q = r * inv_cut;
      const double a = 1.0 - q;
      const double a2 = a * a;
      const double dw_over_r = dw_norm * inv_cut * a2 * a2 * a * (1.0 + 5.0 * q);    // dW/dr / r

      double fx, fy, fz;
      if (!solid_pair) {
        const double fpress = -(pn2_i + pn2[j]) * dw_over_r;    // times (x_i - x_j)
        const double fvisc = (inv_n2_i + inv_n2[j]) * mu_i[jtype] * dw_over_r;    // (v_i - v_j)
        fx = fpress * delx + fvisc * (vxi - vel[j][0]);
        fy = fpress * dely + fvisc * (vyi - vel[j][1]);
        fz = fpress * delz + fvisc * (vzi - vel[j][2]);
      } else {
        // two atoms of one body: the atoms' own (rigid) velocities, viscous term only
        const double fvisc = (inv_n2_i + inv_n2[j]) * mu_default * dw_over_r;
        fx = fvisc * (v[i][0] - v[j][0]);
        fy = fvisc * (v[i][1] - v[j][1]);
        fz = fvisc * (v[i][2] - v[j][2]);
      }

      fxi += fx;
      fyi += fy;
      fzi += fz;
      if (newton_pair || j < nlocal) {
        f[j][0] -= fx;
        f[j][1] -= fy;
        f[j][2] -= fz;
      }
      if (evflag) ev_tally_xyz(i, j, nlocal, newton_pair, 0.0, 0.0, fx, fy, fz, delx, dely, delz);
    }
    f[i][0] += fxi;
    f[i][1] += fyi;
    f[i][2] += fzi;
  }
}

/* ---------------------------------------------------------------------- */

void PairSPHAdami::grow_peratom()
{
  if (atom->nmax <= nmax) return;
  nmax = atom->nmax;
  memory->destroy(ndens);
  memory->destroy(press);
  memory->destroy(pn2);
  memory->destroy(inv_n2);
  memory->destroy(vel);
  memory->destroy(adami);
  memory->destroy(density);
  memory->destroy(nsolid);
  memory->destroy(solid_fraction);
  memory->create(ndens, nmax, "sph/adami:ndens");
  memory->create(nsolid, nmax, "sph/adami:nsolid");
  memory->create(solid_fraction, nmax, "sph/adami:solid_fraction");
  memory->create(press, nmax, "sph/adami:press");
  memory->create(pn2, nmax, "sph/adami:pn2");
  memory->create(inv_n2, nmax, "sph/adami:inv_n2");
  memory->create(vel, nmax, 3, "sph/adami:vel");
  memory->create(adami, nmax, NSUM, "sph/adami:adami");
  memory->create(density, nmax, "sph/adami:density");
}

/* ---------------------------------------------------------------------- */

double PairSPHAdami::parse_number(const char *keyword, const char *value, bool positive)
{
  return SuspUtils::parse_number(error, "sph/adami", keyword, value, positive);
}

/* ----------------------------------------------------------------------
   pair_style sph/adami keyword value ...
------------------------------------------------------------------------- */

void PairSPHAdami::settings(int narg, char **arg)
{
  if (narg == 0)
    error->all(FLERR, "Pair style sph/adami: missing arguments (keywords: {})", KEYWORD_LIST);

  bool seen_rho0 = false, seen_c = false, seen_mu = false, seen_cut = false;
  fluid_spec.clear();
  solid_spec.clear();
  p0 = 0.0;
  rigid = 0;
  gravity[0] = gravity[1] = gravity[2] = 0.0;

  int iarg = 0;
  while (iarg < narg) {
    const char *key = arg[iarg];
    auto need = [&](int n) {
      if (iarg + n >= narg)
        error->all(FLERR, "Pair style sph/adami: keyword {} needs {} value(s)", key, n);
    };
    if (strcmp(key, "rho0") == 0) {
      need(1);
      rho0 = parse_number("rho0", arg[iarg + 1], true);
      seen_rho0 = true;
      iarg += 2;
    } else if (strcmp(key, "c") == 0) {
      need(1);
      soundspeed = parse_number("c", arg[iarg + 1], true);
      seen_c = true;
      iarg += 2;
    } else if (strcmp(key, "mu") == 0) {
      need(1);
      mu_default = parse_number("mu", arg[iarg + 1], true);
      seen_mu = true;
      iarg += 2;
    } else if (strcmp(key, "cutoff") == 0) {
      need(1);
      cut = parse_number("cutoff", arg[iarg + 1], true);
      seen_cut = true;
      iarg += 2;
    } else if (strcmp(key, "p0") == 0) {
      need(1);
      p0 = parse_number("p0", arg[iarg + 1], false);
      if (p0 < 0.0) error->all(FLERR, "Pair style sph/adami: p0 must be >= 0, got {}", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(key, "gravity") == 0) {
      need(3);
      for (int k = 0; k < 3; k++) gravity[k] = parse_number("gravity", arg[iarg + 1 + k], false);
      iarg += 4;
    } else if (strcmp(key, "rigid") == 0) {
      need(1);
      if (strcmp(arg[iarg + 1], "yes") == 0)
        rigid = 1;
      else if (strcmp(arg[iarg + 1], "no") == 0)
        rigid = 0;
      else
        error->all(FLERR, "Pair style sph/adami: rigid must be yes or no, got '{}'",
                   arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(key, "fluid") == 0 || strcmp(key, "solid") == 0) {
      auto &spec = (key[0] == 'f') ? fluid_spec : solid_spec;
      iarg++;
      while (iarg < narg && !is_keyword(arg[iarg])) spec.emplace_back(arg[iarg++]);
      if (spec.empty())
        error->all(FLERR, "Pair style sph/adami: keyword {} needs at least one atom type", key);
    } else {
      error->all(FLERR, "Pair style sph/adami: unknown keyword '{}' (allowed: {})", key,
                 KEYWORD_LIST);
    }
  }

  if (!seen_rho0) error->all(FLERR, "Pair style sph/adami: missing keyword rho0");
  if (!seen_c) error->all(FLERR, "Pair style sph/adami: missing keyword c");
  if (!seen_mu) error->all(FLERR, "Pair style sph/adami: missing keyword mu");
  if (!seen_cut) error->all(FLERR, "Pair style sph/adami: missing keyword cutoff");
  if (fluid_spec.empty()) error->all(FLERR, "Pair style sph/adami: missing keyword fluid");

  tait_b = rho0 * soundspeed * soundspeed / 7.0;
  inv_cut = 1.0 / cut;
  w_norm = 495.0 / (32.0 * MY_PI * cut * cut * cut);
  dw_norm = -w_norm * inv_cut * (56.0 / 3.0);
  cutforce = cut;

  if (allocated) resolve_types();
}

/* ----------------------------------------------------------------------
   turn the fluid/solid type ranges into a per-type kind
------------------------------------------------------------------------- */

void PairSPHAdami::resolve_types()
{
  const int ntypes = atom->ntypes;
  for (int t = 1; t <= ntypes; t++) kind[t] = -1;
  have_solid = 0;

  auto apply = [&](const std::vector<std::string> &spec, int k, const char *name) {
    for (const auto &s : spec) {
      int lo = 1, hi = ntypes;
      const auto star = s.find('*');
      auto to_int = [&](const std::string &t) {
        char *end = nullptr;
        const long val = strtol(t.c_str(), &end, 10);
        if (t.empty() || *end != '\0')
          error->all(FLERR, "Pair style sph/adami: {} type '{}' is not an atom type or range", name,
                     s);
        return (int) val;
      };
      if (star == std::string::npos) {
        lo = hi = to_int(s);
      } else {
        if (star > 0) lo = to_int(s.substr(0, star));
        if (star + 1 < s.size()) hi = to_int(s.substr(star + 1));
      }
      if (lo < 1 || hi > ntypes || lo > hi)
        error->all(FLERR, "Pair style sph/adami: {} type '{}' out of range (1-{})", name, s,
                   ntypes);
      for (int t = lo; t <= hi; t++) {
        if (kind[t] != -1)
          error->all(FLERR, "Pair style sph/adami: atom type {} is listed as fluid and solid", t);
        kind[t] = k;
        if (k == SOLID) have_solid = 1;
      }
    }
  };
  apply(fluid_spec, FLUID, "fluid");
  apply(solid_spec, SOLID, "solid");
}

/* ---------------------------------------------------------------------- */

void PairSPHAdami::allocate()
{
  allocated = 1;
  const int n = atom->ntypes + 1;
  memory->create(setflag, n, n, "sph/adami:setflag");
  memory->create(cutsq, n, n, "sph/adami:cutsq");
  memory->create(mu_ij, n, n, "sph/adami:mu_ij");
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) {
      setflag[i][j] = 0;
      mu_ij[i][j] = 0.0;
    }
  kind = new int[n];
  mu_type = new double[n];
  for (int i = 0; i < n; i++) mu_type[i] = mu_default;
  resolve_types();
}

/* ----------------------------------------------------------------------
   pair_coeff I J [viscosity mu]   (viscosity only for I = J, a fluid type)
------------------------------------------------------------------------- */

void PairSPHAdami::coeff(int narg, char **arg)
{
  if (narg != 2 && narg != 4)
    error->all(FLERR, "Pair style sph/adami: pair_coeff takes I J [viscosity value], got {} "
               "arguments", narg);
  if (!allocated) allocate();

  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);

  double mu_new = -1.0;
  if (narg == 4) {
    if (strcmp(arg[2], "viscosity") != 0)
      error->all(FLERR, "Pair style sph/adami: unknown pair_coeff keyword '{}' (allowed: "
                 "viscosity)", arg[2]);
    mu_new = parse_number("viscosity", arg[3], true);
    if (ilo != jlo || ihi != jhi)
      error->all(FLERR, "Pair style sph/adami: pair_coeff viscosity needs I = J (a fluid type)");
  }

  int count = 0;
  for (int i = ilo; i <= ihi; i++) {
    if (mu_new > 0.0) {
      if (kind[i] != FLUID)
        error->all(FLERR, "Pair style sph/adami: pair_coeff viscosity given for type {}, which "
                   "is not a fluid type", i);
      mu_type[i] = mu_new;
    }
    for (int j = std::max(jlo, i); j <= jhi; j++) {
      setflag[i][j] = 1;
      count++;
    }
  }
  if (count == 0) error->all(FLERR, "Pair style sph/adami: pair_coeff sets no type pair");
}

/* ---------------------------------------------------------------------- */

void PairSPHAdami::init_style()
{
  resolve_types();
  for (int t = 1; t <= atom->ntypes; t++)
    if (kind[t] < 0)
      error->all(FLERR, "Pair style sph/adami: atom type {} is neither fluid nor solid", t);
  if (!comm->ghost_velocity)
    error->all(FLERR, "Pair style sph/adami needs velocities of ghost atoms: use comm_modify "
               "vel yes");
  if (!atom->rmass_flag && !atom->mass)
    error->all(FLERR, "Pair style sph/adami needs per-type or per-atom masses");
  if (rigid && !atom->molecule_flag)
    error->all(FLERR, "Pair style sph/adami: rigid yes needs molecule IDs (e.g. atom_style "
               "bond)");
  neighbor->add_request(this);
}

/* ---------------------------------------------------------------------- */

double PairSPHAdami::init_one(int i, int j)
{
  if (setflag[i][j] == 0 && !(setflag[i][i] && setflag[j][j]))
    error->all(FLERR, "Pair style sph/adami: pair coefficients for types {} {} are not set", i, j);

  double mu = 0.0;
  if (kind[i] == FLUID && kind[j] == FLUID)
    mu = 2.0 * mu_type[i] * mu_type[j] / (mu_type[i] + mu_type[j]);
  else if (kind[i] == FLUID)
    mu = mu_type[i];
  else if (kind[j] == FLUID)
    mu = mu_type[j];
  mu_ij[i][j] = mu_ij[j][i] = mu;
  return cut;
}

/* ---------------------------------------------------------------------- */

int PairSPHAdami::pack_forward_comm(int n, int *list, double *buf, int /*pbc_flag*/,
                                    int * /*pbc*/)
{
  int m = 0;
  if (comm_stage == COMM_DENSITY) {
    for (int k = 0; k < n; k++) buf[m++] = ndens[list[k]];
  } else {
    for (int k = 0; k < n; k++) {
      const int j = list[k];
      buf[m++] = press[j];
      buf[m++] = vel[j][0];
      buf[m++] = vel[j][1];
      buf[m++] = vel[j][2];
    }
  }
  return m;
}

void PairSPHAdami::unpack_forward_comm(int n, int first, double *buf)
{
  int m = 0;
  const int last = first + n;
  if (comm_stage == COMM_DENSITY) {
    for (int i = first; i < last; i++) ndens[i] = buf[m++];
  } else {
    int *type = atom->type;
    for (int i = first; i < last; i++) {
      if (kind[type[i]] == SOLID) {
        press[i] = buf[m];
        vel[i][0] = buf[m + 1];
        vel[i][1] = buf[m + 2];
        vel[i][2] = buf[m + 3];
        pn2[i] = press[i] * inv_n2[i];
      }
      m += 4;
    }
  }
}

int PairSPHAdami::pack_reverse_comm(int n, int first, double *buf)
{
  int m = 0;
  const int last = first + n;
  if (comm_stage == COMM_DENSITY) {
    for (int i = first; i < last; i++) {
      buf[m++] = ndens[i];
      buf[m++] = nsolid[i];
    }
  } else {
    int *type = atom->type;
    for (int i = first; i < last; i++) {
      const bool solid = kind[type[i]] == SOLID;
      for (int k = 0; k < NSUM; k++) buf[m++] = solid ? adami[i][k] : 0.0;
    }
  }
  return m;
}

void PairSPHAdami::unpack_reverse_comm(int n, int *list, double *buf)
{
  int m = 0;
  if (comm_stage == COMM_DENSITY) {
    for (int k = 0; k < n; k++) {
      ndens[list[k]] += buf[m++];
      nsolid[list[k]] += buf[m++];
    }
  } else {
    int *type = atom->type;
    for (int k = 0; k < n; k++) {
      const int j = list[k];
      if (kind[type[j]] == SOLID)
        for (int c = 0; c < NSUM; c++) adami[j][c] += buf[m + c];
      m += NSUM;
    }
  }
}

/* ---------------------------------------------------------------------- */

void *PairSPHAdami::extract(const char *name, int &dim)
{
  dim = 0;
  if (strcmp(name, "rho0") == 0) return (void *) &rho0;
  if (strcmp(name, "c") == 0) return (void *) &soundspeed;
  if (strcmp(name, "p0") == 0) return (void *) &p0;
  if (strcmp(name, "mu") == 0) return (void *) &mu_default;
  if (strcmp(name, "cutoff") == 0) return (void *) &cut;
  return nullptr;
}

/* ----------------------------------------------------------------------
   per-atom fields for fix pair: number_density, density, pressure
------------------------------------------------------------------------- */

void *PairSPHAdami::extract_peratom(const char *name, int &ncol)
{
  ncol = 0;
  if (strcmp(name, "number_density") == 0) return (void *) ndens;
  if (strcmp(name, "solid_fraction") == 0) {
    // sum of W over the solid neighbours / sum over all (self included): 1/2 at a flat
    // wall's surface, 0.63 for a particle on a site of a solid's outermost layer
    if (!solid_fraction) return nullptr;
    for (int i = 0; i < atom->nlocal; i++) solid_fraction[i] = nsolid[i] / ndens[i];
    return (void *) solid_fraction;
  }
  if (strcmp(name, "pressure") == 0) return (void *) press;
  if (strcmp(name, "density") == 0) {
    if (!density) return nullptr;
    int *type = atom->type;
    double *mass = atom->mass;
    double *rmass = atom->rmass;
    for (int i = 0; i < atom->nlocal; i++)
      density[i] = (rmass ? rmass[i] : mass[type[i]]) * ndens[i];
    return (void *) density;
  }
  return nullptr;
}

/* ---------------------------------------------------------------------- */

double PairSPHAdami::memory_usage()
{
  double bytes = Pair::memory_usage();
  bytes += (double) nmax * (7 + 3 + NSUM) * sizeof(double);
  bytes += (double) sf_pairs.capacity() * sizeof(SolidFluidPair);
  return bytes;
}
