/* -*- c++ -*- lammps-susp: helpers shared by the project's styles */

#ifndef LMP_SUSP_UTILS_H
#define LMP_SUSP_UTILS_H

#include "error.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <string>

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
