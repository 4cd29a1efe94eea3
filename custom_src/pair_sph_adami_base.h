/* -*- c++ -*- ----------------------------------------------------------
   lammps-susp: pair style sph/adami, what its CPU and KOKKOS versions share

   The style's parameters and their parsing (pair_style, pair_coeff), the type tables (fluid
   or solid, viscosity per type pair), the checks of the setup and the parameters that
   extract() gives. The formulas are in sph_adami_model.h; the computation is in
   PairSPHAdami (CPU) and PairSPHAdamiKokkos. See docs/styles/pair_sph_adami.rst for the syntax.
------------------------------------------------------------------------- */

#ifndef LMP_SUSP_PAIR_SPH_ADAMI_BASE_H
#define LMP_SUSP_PAIR_SPH_ADAMI_BASE_H

#include "pair.h"
#include "sph_adami_model.h"

#include <string>
#include <vector>

namespace LAMMPS_NS {

class PairSPHAdamiBase : public Pair {
 public:
  PairSPHAdamiBase(class LAMMPS *);
  ~PairSPHAdamiBase() override;

  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  void *extract(const char *, int &) override;

 protected:
  // parameters (SI units when used with units si)
  double rho0;          // rest density of the fluid
  double soundspeed;    // numerical speed of sound c
  double p0;            // background pressure
  double mu_default;    // dynamic viscosity of the fluid
  double cut;           // kernel support radius R (= 3.4 dx in the paper)
  double gravity[3];    // body-force acceleration g felt by the fluid (Adami term)
  double tait_b;        // rho0 c^2 / gamma
  SPHAdamiModel::Kernel kernel;
  int rigid;            // 1: solid atoms with a molecule ID form rigid bodies
  double transport_p;   // background pressure of the transport velocity p_b (0: keyword off)
  int simd_request;     // keyword simd: yes (default) or no (the CPU loops only)
  double visc_beta;     // keyword viscous: the central part beta of the viscous term,
                        // (1 - beta) Morris + beta central; 0 morris (default), 1 central

  // type tables, filled by allocate() and resolve_types(); the type ranges as given, behind a
  // pointer so that the KOKKOS twin's functor copies stay plain data
  struct TypeSpecs {
    std::vector<std::string> fluid, solid;
  };
  TypeSpecs *specs;
  int *kind;          // per type: FLUID or SOLID, -1 if unassigned
  double *mu_type;    // per type viscosity (fluid types)
  double **mu_ij;     // viscosity per type pair (harmonic mean of two fluids)
  int have_solid;     // some type is solid
  int uniform_mu;     // every fluid type has the viscosity mu_uniform
  double mu_uniform;

  // the fluid atoms' solid fraction only on the steps fix pair asks for it (solid_fraction 1
  // in fix pair sets the flag extract("solid_fraction_flag") points to), else every step
  int fraction_on_demand, fraction_flag;
  int fraction_wanted() const { return !fraction_on_demand || fraction_flag; }

  void allocate();
  void resolve_types();
};

}    // namespace LAMMPS_NS

#endif
