/* -*- c++ -*- ----------------------------------------------------------
   lammps-susp: pair style sph/adami

   Quasi-incompressible SPH for a Newtonian fluid with solid (wall and rigid-body)
   particles, after Kijanski, Krach & Steeb, Materials 13 (2020) 2324, eqs. 14-16:
   Wendland C4 kernel, number density by summation, Tait equation of state with background
   pressure, pressure and Morris viscous forces with harmonic-mean viscosity, and the
   Adami, Hu & Adams (J. Comput. Phys. 231 (2012) 7057) fictitious pressure and velocity of
   solid particles. The per-atom fields live in this style (no atom_style sph needed).
   See custom_src/doc/pair_sph_adami.rst for the syntax.
------------------------------------------------------------------------- */

#ifndef LMP_SUSP_PAIR_SPH_ADAMI_H
#define LMP_SUSP_PAIR_SPH_ADAMI_H

#include "pair.h"

#include <string>
#include <vector>

namespace LAMMPS_NS {

class PairSPHAdami : public Pair {
 public:
  PairSPHAdami(class LAMMPS *);
  ~PairSPHAdami() override;

  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;

  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;

  void *extract(const char *, int &) override;
  void *extract_peratom(const char *, int &) override;
  double memory_usage() override;

  // kernel, public so that the /omp variant and tests share one definition
  double kernel_w(double r) const;
  double kernel_dw(double r) const;

 protected:
  enum Kind { FLUID = 0, SOLID = 1 };
  enum CommStage { COMM_DENSITY, COMM_ADAMI_SUMS, COMM_SOLID_STATE };

  // parameters (SI units when used with units si)
  double rho0;          // rest density of the fluid
  double soundspeed;    // numerical speed of sound c
  double p0;            // background pressure
  double mu_default;    // dynamic viscosity of the fluid
  double cut;           // kernel support radius R (= 3.4 dx in the paper)
  double gravity[3];    // body-force acceleration g felt by the fluid (Adami term)
  double tait_b;        // rho0 c^2 / gamma
  double w_norm;        // 495 / (32 pi R^3)
  double dw_norm;       // -495/(32 pi R^4) * 56/3
  double inv_cut;

  std::vector<std::string> fluid_spec, solid_spec;    // type ranges as given
  int *kind;         // per type: FLUID or SOLID, -1 if unassigned
  double *mu_type;   // per type viscosity (fluid types)
  double **mu_ij;    // harmonic mean viscosity per type pair
  int have_solid;
  int rigid;    // 1: solid atoms with a molecule ID form rigid bodies (intra-body couples,
                // Adami extrapolation relative to the rigid motion)

  // per-atom fields, local + ghost
  int nmax;
  double *ndens;      // number density n_i = sum_j W_ij (self included)
  double *press;      // fluid: Tait pressure; solid: Adami fictitious pressure p*
  double *pn2;        // p_i / n_i^2
  double *inv_n2;     // 1 / n_i^2
  double **vel;       // fluid: velocity; solid: Adami fictitious velocity v*
  double **adami;     // solid sums (see NSUM in the .cpp)
  double *density;    // rho_i = m_i n_i, filled on request for output
  double *nsolid;     // sum of W over solid neighbours (self included for solid atoms)
  double *solid_fraction;    // nsolid / ndens, filled on request for output

  // solid-fluid pairs found in the density pass, reused for the Adami sums
  struct SolidFluidPair {
    int s, f;
    double w;
  };
  std::vector<SolidFluidPair> sf_pairs;

  int comm_stage;

  void allocate();
  void grow_peratom();
  void resolve_types();
  double parse_number(const char *keyword, const char *value, bool positive);
  void density_pass();
  void equation_of_state(int first, int last);
  void adami_pass();
  void force_pass(int eflag, int vflag);
  static void rigid_rotation(const double *fit, double *omega);
};

}    // namespace LAMMPS_NS

#endif
