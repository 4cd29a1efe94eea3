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
#include "susp_utils.h"

#include <cmath>
#include <string>
#include <vector>

// AVX2 inner loops (pair_sph_adami_avx2.cpp), chosen at run time on CPUs that have AVX2
#if defined(__x86_64__) && defined(__GNUC__)
#define SUSP_HAVE_AVX2 1
#else
#define SUSP_HAVE_AVX2 0
#endif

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
  double *nsolid;     // sum of W over solid neighbours (self included for solid atoms)
  double *output;     // density or solid fraction, filled on request (extract_peratom)
  int noutput;        // length of output (allocated at the first request)
  // the fluid atoms' nsolid only on the steps fix pair asks for it (solid_fraction 1 in fix
  // pair: it sets the flag extract("solid_fraction_flag") points to), else every step
  int fraction_on_demand, fraction_flag, fraction_now;

  // Adami sums of solid atoms only (see NSUM in the .cpp): row solid_row[i] of sums for a
  // solid atom i (local or ghost), -1 for a fluid atom; nsum columns (the rigid-motion fit
  // only with rigid yes)
  int *solid_row;
  double **sums;
  int nsum, maxrows;
  // the index holds while the atoms keep their indices, i.e. until the next neighbour-list
  // build (neighbor->ncalls then; -1: none yet, or the per-atom arrays were reallocated)
  bigint rows_build;
  int rows_nall, rows_count, rows_local;    // rows_local: rows of owned atoms (the first)

  // what the force pass reads of atom j, in one cache line: position, velocity (fluid) or
  // Adami's v* (solid), p/n^2 with p* for a solid, 1/n^2
  struct alignas(64) AtomState {
    double x[3];
    double v[3];
    double pn2;
    double inv_n2;
  };
  AtomState *state;

  // pairs found in the density pass and reused, with their W: solid-fluid pairs from the
  // lists of fluid atoms (sf_pairs) and of solid atoms (solid_pairs; the force pass takes a
  // solid's forces from these instead of its list) for the Adami sums and the solid
  // fraction; pairs of atoms of one body (rigid-motion fit, viscous couples)
  struct KernelPair {
    int s, f;
    double w;
  };
  struct alignas(64) PairBuffer {    // one cache line per thread's buffer: no false sharing
    std::vector<KernelPair> data;
    int n = 0;
    // room for extra more pairs; grows by a quarter beyond the need (reserve first: a
    // plain resize would double the capacity)
    void reserve_more(int extra)
    {
      const size_t need = (size_t) n + extra;
      if (need <= data.size()) return;
      data.reserve(need + need / 4);
      data.resize(need + need / 4);
    }
  };

  // threads: the /omp variant sets nthreads from 'package omp'; the plain style runs the
  // same functions with one thread. Thread t > 0 accumulates into its own arrays, summed
  // into the atoms' arrays afterwards.
  int nthreads;
  // threads for copying n atoms' values into or out of a comm buffer (few: not worth a fork)
  int comm_threads(int n) const { return (nthreads > 1 && n >= 4096) ? nthreads : 1; }
  SuspUtils::ThreadArrays ndens_thr;    // number density, 1 per atom
  SuspUtils::ThreadArrays force_thr;    // forces, 3 per atom
  SuspUtils::ThreadArrays sums_thr;     // Adami sums, nsum per solid row
  std::vector<PairBuffer> sf_pairs, solid_pairs, body_pairs;    // one per thread
  std::vector<int> split_density, split_force;    // ilist range of each thread per pass
  bigint split_build;    // neighbor->ncalls when the splits were made (-1: never)
  int split_inum, split_nt;
  int uniform_mu;       // every fluid type has the same viscosity mu_uniform: the force pass
  double mu_uniform;    // needs no type per pair
  int simd_request;     // keyword simd: yes (default) or no
  int simd;             // this run uses the AVX2 loops (simd yes and the CPU has AVX2, FMA)
  double simd_extract;  // simd as extract("simd") gives it (1.0 or 0.0)

  int comm_stage;

  void allocate();
  void grow_peratom();
  int solid_rows(int nall);
  int index_solid_rows(int nall);
  void grow_thread_arrays(int nt);
  void resolve_types();
  double parse_number(const char *keyword, const char *value, bool positive);
  template <int NEWTON>
  void density_range(int iifrom, int iito, double *nd, PairBuffer &sfp, PairBuffer &solidp,
                     PairBuffer &bodyp);
  template <int NEWTON, int SOLID_I>
  double density_row(int i, const int *jlist, int jnum, double *nd, KernelPair *out, int &nout,
                     tagint imol, PairBuffer &bodyp);
  void equation_of_state(int first, int last);
  void adami_pass(int nt);
  void balance(int nt, bool fluid_only, std::vector<int> &bounds);
  template <int NEWTON, int TALLY, int UNIFORM_MU>
  void force_range(int iifrom, int iito, double *fr, const PairBuffer &solidp,
                   const PairBuffer &bodyp);
  static void rigid_rotation(const double *fit, double *omega);

  // Wendland C4 kernel at rsq < R^2 (inv_r = 1/R): W, and dW/dr / r with
  // dwr_norm = -495/(32 pi R^4) (56/3) / R
  static double kernel_w(double rsq, double inv_r, double w_norm)
  {
    const double q = sqrt(rsq) * inv_r;
    const double a = 1.0 - q;
    const double a2 = a * a;
    return w_norm * a2 * a2 * a2 * (1.0 + 6.0 * q + (35.0 / 3.0) * q * q);
  }
  static double dw_over_r(double rsq, double inv_r, double dwr_norm)
  {
    const double q = sqrt(rsq) * inv_r;
    const double a = 1.0 - q;
    const double a2 = a * a;
    return dwr_norm * a2 * a2 * a * (1.0 + 5.0 * q);
  }
  // the force on i from j (the model in the .cpp), dwr = dW/dr / r; a solid's state
  // carries p*, v*
  static void pair_force(const AtomState &si, const AtomState &sj, double delx, double dely,
                         double delz, double dwr, double mu, double &fx, double &fy, double &fz)
  {
    const double fpress = -(si.pn2 + sj.pn2) * dwr;             // times (x_i - x_j)
    const double fvisc = (si.inv_n2 + sj.inv_n2) * mu * dwr;    // times (v_i - v_j)
    fx = fpress * delx + fvisc * (si.v[0] - sj.v[0]);
    fy = fpress * dely + fvisc * (si.v[1] - sj.v[1]);
    fz = fpress * delz + fvisc * (si.v[2] - sj.v[2]);
  }

  // AVX2 rows of fluid atoms and of solid atoms outside rigid bodies (state[j].x holds the
  // positions, state[j].v[0] != 0 marks a solid j during the density pass)
  static bool cpu_has_avx2();
#if SUSP_HAVE_AVX2
  template <int NEWTON, int SOLID_I>
  double density_row_avx2(int i, const int *jlist, int jnum, double *nd, KernelPair *out,
                          int &nout) const;
  template <int NEWTON, int UNIFORM_MU>
  void force_row_avx2(int i, const int *jlist, int jnum, dbl3 *f, double *fi) const;
#endif
};

//! sph/adami/omp: the same passes run by the threads of 'package omp' (comm->nthreads)
class PairSPHAdamiOMP : public PairSPHAdami {
 public:
  PairSPHAdamiOMP(class LAMMPS *);
  void compute(int, int) override;
};

}    // namespace LAMMPS_NS

#endif
