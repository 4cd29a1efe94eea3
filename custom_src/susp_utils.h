/* -*- c++ -*- lammps-susp: helpers shared by the project's styles */

#ifndef LMP_SUSP_UTILS_H
#define LMP_SUSP_UTILS_H

#include "error.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#if defined(_OPENMP)
#include <omp.h>
#endif

namespace LAMMPS_NS {

//! the layout of LAMMPS's per-atom x, v, f arrays (one contiguous block of 3 doubles per atom)
struct dbl3 {
  double x, y, z;
};

//! number of the calling thread inside an OpenMP parallel region, 0 outside or without OpenMP
inline int susp_thread_id()
{
#if defined(_OPENMP)
  return omp_get_thread_num();
#else
  return 0;
#endif
}

namespace SuspUtils {

  //! threads for one compute: the /omp styles' count, or 1 when per-pair tallies are needed,
  //! the work is too small to share, or the plugin was built without OpenMP
  inline int thread_count(int nthreads, bool serial_only, int nwork)
  {
#if defined(_OPENMP)
    return (serial_only || nwork < 2 * nthreads) ? 1 : nthreads;
#else
    (void) nthreads, (void) serial_only, (void) nwork;
    return 1;
#endif
  }

  //! [lo, hi): thread tid's share of n items split into nt equal ranges
  inline void thread_range(int n, int tid, int nt, int &lo, int &hi)
  {
    lo = (int) ((long) n * tid / nt);
    hi = (int) ((long) n * (tid + 1) / nt);
  }

  //! Private copies of a per-atom array (ncomp doubles per atom) for threads 1..nt-1 of a
  //! pair style; thread 0 writes the atoms' own array, and reduce() adds the copies to it.
  class ThreadArrays {
   public:
    explicit ThreadArrays(int ncomp) : ncomp(ncomp), stride(0) {}

    //! room for nt threads and nmax atoms (kept when already large enough)
    void grow(int nt, int nmax)
    {
      if (nt <= 1) return;
      const size_t want = (size_t) ncomp * nmax;
      if (want > stride) {
        stride = want;
        data.assign((size_t) (nt - 1) * stride, 0.0);
      } else if (data.size() < (size_t) (nt - 1) * stride) {
        data.resize((size_t) (nt - 1) * stride, 0.0);
      }
    }

    //! where thread tid accumulates: own for thread 0, else its copy zeroed over natoms
    double *slot(int tid, double *own, int natoms)
    {
      if (tid == 0) return own;
      double *copy = data.data() + (size_t) (tid - 1) * stride;
      for (size_t k = 0; k < (size_t) ncomp * natoms; k++) copy[k] = 0.0;
      return copy;
    }

    //! own += the copies of threads 1..nt-1 over the first natoms atoms
    void reduce(double *own, int nt, int natoms) const
    {
      if (nt <= 1) return;
      const long n = (long) ncomp * natoms;
#if defined(_OPENMP)
#pragma omp parallel for num_threads(nt) schedule(static)
#endif
      for (long k = 0; k < n; k++)
        for (int t = 1; t < nt; t++) own[k] += data[(size_t) (t - 1) * stride + k];
    }

    double bytes() const { return (double) data.capacity() * sizeof(double); }

   private:
    int ncomp;
    size_t stride;
    std::vector<double> data;
  };

  //! a finite number from an argument; the error names the style, the argument and the value
  inline double parse_number(Error *error, const std::string &style, const char *name,
                             const char *value, bool positive)
  {
    char *end = nullptr;
    errno = 0;
    const double x = strtod(value, &end);
    if (end == value || *end != '\0' || errno == ERANGE || !std::isfinite(x))
      error->all(FLERR, "Pair style {}: {} must be a finite number, got '{}'", style, name,
                 value);
    if (positive && !(x > 0.0))
      error->all(FLERR, "Pair style {}: {} must be positive, got {}", style, name, value);
    return x;
  }

}    // namespace SuspUtils
}    // namespace LAMMPS_NS

#endif
