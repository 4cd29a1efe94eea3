/* -*- c++ -*- ----------------------------------------------------------
   lammps-susp: the formulas of pair style sph/adami, shared by its CPU loops
   (pair_sph_adami.cpp) and its KOKKOS twin (pair_sph_adami_kokkos.cpp)

   Model (Kijanski, Krach & Steeb 2020, eqs. 8, 14-16; Adami, Hu & Adams 2012), with
   support R and q = r/R < 1:
     W(r)    =  495/(32 pi R^3) (1-q)^6 (1 + 6q + 35/3 q^2)                 Wendland C4
     dW/dr   = -495/(32 pi R^4) (56/3) q (1-q)^5 (1 + 5q)
     n_i     = sum_j W_ij (self included)                                  number density
     p_i     = rho0 c^2/7 ((m_i n_i/rho0)^7 - 1) + p0                      Tait, fluid
   solid particle s, sums over its fluid neighbours f:
     v*_s    = 2 v_s - sum_f v_f W_sf / sum_f W_sf
     p*_s    = (sum_f p_f W_sf + (g - a_s) . sum_f rho_f (x_s - x_f) W_sf) / sum_f W_sf
   force on i from j (not both solid), e_ij = (x_i - x_j)/r_ij:
     F_ij    = -(p_i/n_i^2 + p_j/n_j^2) dW/dr e_ij
               + (1/n_i^2 + 1/n_j^2) mu_ij (v_i - v_j)/r_ij dW/dr,   F_ji = -F_ij
   with p*, v* in place of p, v for a solid j and mu_ij = 2 mu_i mu_j/(mu_i + mu_j).
   With "rigid yes" an atom s of a rigid body extrapolates relative to the body's rigid motion,
     v*_s   += omega_s x (x~_f - x_s),   x~_f = sum_f x_f W_sf / sum_f W_sf,
   omega_s fitted to the velocities of the body's atoms around s (rigid_fit_add and
   rigid_rotation below), and two atoms of one body feel the viscous term with their own
   velocities (the couple that restores the torque of the symmetric stress; see the manual).
   With "viscous central" the viscous term is the central form 5 (1/n_i^2 + 1/n_j^2) mu
   (e_ij . (v_i - v_j)) e_ij dW/dr / r (central_viscous_factor below), which conserves the
   angular momentum of every pair; the couple inside a body is then not needed (central forces
   between the atoms of one body add up to no force and no torque) and is left out. With
   "viscous mixed beta" it is 1 - beta times the Morris term (and its couple) plus beta times
   the central form: the continuum's mu lap v + 2 beta mu grad div v, the Newtonian stress's
   divergence with the shear viscosity mu and the bulk viscosity (2 beta - 1/3) mu (the
   Morris term's is -mu/3, the central form's 5/3 mu).
   With "transport p_b" (the transport-velocity formulation, Adami, Hu & Adams, J. Comput.
   Phys. 241 (2013) 292, with the volumes V = 1/n) a fluid atom i also collects the
   background-pressure force of every neighbour j, fluid or solid,
     F~_ij  = -p_b (1/n_i^2 + 1/n_j^2) dW/dr e_ij,
   which enters only its transport velocity: v~_i = v_i + dt/2 F~_i/m_i, and the atom moves
   with v~_i, i.e. dt^2/2 F~_i/m_i further per step (fix sph/adami/transport). The paper's
   extra stress rho v (v~ - v) in the momentum equation is left out (v~ - v = dt/2 F~/m;
   how large it is next to bodies: the manual's Bodies page).

   Every function is inline and, compiled with Kokkos, callable on the device.
------------------------------------------------------------------------- */

#ifndef LMP_SUSP_SPH_ADAMI_MODEL_H
#define LMP_SUSP_SPH_ADAMI_MODEL_H

#include <cmath>

#if defined(KOKKOS_INLINE_FUNCTION)
#define SUSP_INLINE KOKKOS_INLINE_FUNCTION
#else
#define SUSP_INLINE inline
#endif

namespace LAMMPS_NS {
namespace SPHAdamiModel {

  //! what a type is to the style
  enum Kind { FLUID = 0, SOLID = 1 };

  //! Columns of the sums a solid atom s collects over its neighbours: over its fluid
  //! neighbours f the Adami sums, over the atoms j of its own body (rigid yes) the
  //! rigid-motion fit M omega = b with M = sum W (d.d I - d d^T), b = sum W d x (v_j - v_s),
  //! d = x_j - x_s (M packed as M00 M01 M02 M11 M12 M22).
  enum SumColumn {
    SUM_W = 0,          // sum W
    SUM_PW = 1,         // sum p_f W
    SUM_VW = 2,         // sum v_f W (3)
    SUM_RHO_DW = 5,     // sum rho_f (x_s - x_f) W (3)
    SUM_DW = 8,         // sum (x_s - x_f) W (3)
    FIT_M = 11,         // the fit's matrix (6)
    FIT_B = 17,         // the fit's right-hand side (3)
    NSUM_ADAMI = 11,    // columns without the fit (rigid no)
    NSUM = 20
  };

  //! kernel constants for support R: 1/R, R^2, W's factor 495/(32 pi R^3) and the factor of
  //! dW/dr / r, -495/(32 pi R^4) (56/3) / R
  struct Kernel {
    double inv_cut, cutsq, w_norm, dwr_norm;
  };

  inline Kernel make_kernel(double cut)
  {
    constexpr double PI = 3.14159265358979323846;
    Kernel k;
    k.inv_cut = 1.0 / cut;
    k.cutsq = cut * cut;
    k.w_norm = 495.0 / (32.0 * PI * cut * cut * cut);
    k.dwr_norm = -k.w_norm * k.inv_cut * (56.0 / 3.0) * k.inv_cut;
    return k;
  }

  //! W at rsq < R^2
  SUSP_INLINE double kernel_w(double rsq, double inv_cut, double w_norm)
  {
    const double q = sqrt(rsq) * inv_cut;
    const double a = 1.0 - q;
    const double a2 = a * a;
    return w_norm * a2 * a2 * a2 * (1.0 + 6.0 * q + (35.0 / 3.0) * q * q);
  }

  //! dW/dr / r at rsq < R^2
  SUSP_INLINE double kernel_dw_over_r(double rsq, double inv_cut, double dwr_norm)
  {
    const double q = sqrt(rsq) * inv_cut;
    const double a = 1.0 - q;
    const double a2 = a * a;
    return dwr_norm * a2 * a2 * a * (1.0 + 5.0 * q);
  }

  //! Tait pressure at density ratio rho/rho0, with tait_b = rho0 c^2 / 7
  SUSP_INLINE double tait_pressure(double ratio, double tait_b, double p0)
  {
    const double r2 = ratio * ratio;
    const double r7 = r2 * r2 * r2 * ratio;
    return tait_b * (r7 - 1.0) + p0;
  }

  //! F_ij from p/n^2 and 1/n^2 of both atoms, del = x_i - x_j, dv = v_i - v_j (v*, p* for a
  //! solid) and dwr = dW/dr / r
  SUSP_INLINE void pair_force(double pn2_i, double pn2_j, double inv_n2_i, double inv_n2_j,
                              double delx, double dely, double delz, double dvx, double dvy,
                              double dvz, double dwr, double mu, double &fx, double &fy,
                              double &fz)
  {
    const double fpress = -(pn2_i + pn2_j) * dwr;             // times (x_i - x_j)
    const double fvisc = (inv_n2_i + inv_n2_j) * mu * dwr;    // times (v_i - v_j)
    fx = fpress * delx + fvisc * dvx;
    fy = fpress * dely + fvisc * dvy;
    fz = fpress * delz + fvisc * dvz;
  }

  //! the central form of the viscous term (keyword viscous central): the Morris term's factor
  //! times 5 (e_ij . dv) e_ij instead of dv, a force along e_ij, so that every pair conserves
  //! angular momentum; its kernel moments give mu (lap v + 2 grad div v) for mu lap v
  //! (Monaghan 1997 and Cleary 1998's 2 (d + 2) = 10 with (1/n_i^2 + 1/n_j^2) for 2/(n_i n_j));
  //! adds fvisc * del to the force: returns that factor
  SUSP_INLINE double central_viscous_factor(double inv_n2_i, double inv_n2_j, double delx,
                                            double dely, double delz, double dvx, double dvy,
                                            double dvz, double rsq, double dwr, double mu)
  {
    const double edv = (delx * dvx + dely * dvy + delz * dvz) / rsq;
    return 5.0 * (inv_n2_i + inv_n2_j) * mu * dwr * edv;
  }

  //! the background-pressure force of the transport velocity on i from j, as a factor of
  //! del = x_i - x_j: -p_b (1/n_i^2 + 1/n_j^2) dW/dr / r; the same with the opposite sign on j
  SUSP_INLINE double transport_factor(double inv_n2_i, double inv_n2_j, double dwr, double p_b)
  {
    return -p_b * (inv_n2_i + inv_n2_j) * dwr;
  }

  //! the viscous term alone: two atoms of one rigid body, with their own velocities
  SUSP_INLINE double body_couple_factor(double inv_n2_i, double inv_n2_j, double dwr, double mu)
  {
    return (inv_n2_i + inv_n2_j) * mu * dwr;
  }

  //! a fluid neighbour f of solid s into its sums: W, p_f, v_f, rho_f and d = x_s - x_f
  SUSP_INLINE void adami_add(double *sum, double w, double p_f, double vfx, double vfy,
                             double vfz, double rho_f, double dx, double dy, double dz)
  {
    const double rw = rho_f * w;
    sum[SUM_W] += w;
    sum[SUM_PW] += p_f * w;
    sum[SUM_VW + 0] += vfx * w;
    sum[SUM_VW + 1] += vfy * w;
    sum[SUM_VW + 2] += vfz * w;
    sum[SUM_RHO_DW + 0] += dx * rw;
    sum[SUM_RHO_DW + 1] += dy * rw;
    sum[SUM_RHO_DW + 2] += dz * rw;
    sum[SUM_DW + 0] += dx * w;
    sum[SUM_DW + 1] += dy * w;
    sum[SUM_DW + 2] += dz * w;
  }

  //! the 9 fit terms (M packed, then b) of a pair of atoms of one body, d = x_j - x_i,
  //! dv = v_j - v_i; the same for both atoms of the pair
  SUSP_INLINE void rigid_fit_terms(double w, const double d[3], const double dv[3], double m[9])
  {
    const double rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    m[0] = w * (rsq - d[0] * d[0]);
    m[1] = -w * d[0] * d[1];
    m[2] = -w * d[0] * d[2];
    m[3] = w * (rsq - d[1] * d[1]);
    m[4] = -w * d[1] * d[2];
    m[5] = w * (rsq - d[2] * d[2]);
    m[6] = w * (d[1] * dv[2] - d[2] * dv[1]);
    m[7] = w * (d[2] * dv[0] - d[0] * dv[2]);
    m[8] = w * (d[0] * dv[1] - d[1] * dv[0]);
  }

  //! angular velocity from the fit M omega = b (fit: M packed, then b); zero when the body's
  //! atoms around s do not determine it (e.g. all on one line)
  SUSP_INLINE void rigid_rotation(const double *fit, double *omega)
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

  //! Adami's p*, v* of a solid atom from its sums (gravity g, walls at constant velocity:
  //! a_s = 0), relative to the rigid motion when in_body (rigid yes); a solid atom without
  //! fluid neighbours takes no part in any force and gets p0 and its own velocity
  SUSP_INLINE void adami_state(const double *sum, double vsx, double vsy, double vsz,
                               double gx, double gy, double gz, double p0, bool in_body,
                               double &p_star, double &vx_star, double &vy_star,
                               double &vz_star)
  {
    if (!(sum[SUM_W] > 0.0)) {
      p_star = p0;
      vx_star = vsx;
      vy_star = vsy;
      vz_star = vsz;
      return;
    }
    const double inv_w = 1.0 / sum[SUM_W];
    p_star = (sum[SUM_PW] + gx * sum[SUM_RHO_DW] + gy * sum[SUM_RHO_DW + 1] +
              gz * sum[SUM_RHO_DW + 2]) *
        inv_w;
    vx_star = 2.0 * vsx - sum[SUM_VW] * inv_w;
    vy_star = 2.0 * vsy - sum[SUM_VW + 1] * inv_w;
    vz_star = 2.0 * vsz - sum[SUM_VW + 2] * inv_w;
    if (in_body) {
      // + omega x (x~_f - x_s)
      double omega[3];
      rigid_rotation(sum + FIT_M, omega);
      const double ex = -sum[SUM_DW] * inv_w, ey = -sum[SUM_DW + 1] * inv_w,
                   ez = -sum[SUM_DW + 2] * inv_w;
      vx_star += omega[1] * ez - omega[2] * ey;
      vy_star += omega[2] * ex - omega[0] * ez;
      vz_star += omega[0] * ey - omega[1] * ex;
    }
  }

}    // namespace SPHAdamiModel
}    // namespace LAMMPS_NS

#endif
