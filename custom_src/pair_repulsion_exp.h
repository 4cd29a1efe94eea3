/* -*- c++ -*- ----------------------------------------------------------
   lammps-susp: pair style repulsion/exp

   Exponential repulsion between particles of different rigid bodies (Kijanski, Krach &
   Steeb 2020, eq. 9, applied pair by pair): with s = r - d0,
     F(s) = F0 tau exp(-tau s) / (1 - exp(-tau s))   (repulsive, along the pair),
     E(s) = -F0 ln(1 - exp(-tau s)) - E(rc - d0)      (shifted to 0 at the cutoff),
   s clamped at s_min = 0.01/tau (constant force below it), zero beyond rc, and no force
   between atoms with the same molecule ID. See custom_src/doc/pair_repulsion_exp.rst.
------------------------------------------------------------------------- */

#ifndef LMP_SUSP_PAIR_REPULSION_EXP_H
#define LMP_SUSP_PAIR_REPULSION_EXP_H

#include "pair.h"
#include "susp_utils.h"

namespace LAMMPS_NS {

class PairRepulsionExp : public Pair {
 public:
  PairRepulsionExp(class LAMMPS *);
  ~PairRepulsionExp() override;

  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  double single(int, int, int, int, double, double, double, double &) override;
  void *extract(const char *, int &) override;

  //! s_min = SMIN_FACTOR / tau
  static constexpr double SMIN_FACTOR = 0.01;

  //! force magnitude and shifted energy at distance r for type pair (i, j)
  void force_energy(int itype, int jtype, double r, double &fmag, double &energy) const;

 protected:
  double **f0, **tau, **d0, **cut, **offset;

  // threads: the /omp variant sets nthreads from 'package omp'; thread t > 0 accumulates
  // forces into its own array, summed into the atoms' forces afterwards
  int nthreads;
  SuspUtils::ThreadArrays force_thr;    // 3 per atom

  template <int NEWTON, int TALLY> double compute_range(int iifrom, int iito, double *fr);

  void allocate();
  double parse_number(const char *name, const char *value);
};

//! repulsion/exp/omp: the same forces computed by the threads of 'package omp'
class PairRepulsionExpOMP : public PairRepulsionExp {
 public:
  PairRepulsionExpOMP(class LAMMPS *);
  void compute(int, int) override;
};

}    // namespace LAMMPS_NS

#endif
