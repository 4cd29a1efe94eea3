/* -*- c++ -*- lammps-susp: helpers shared by the project's styles */

#ifndef LMP_SUSP_UTILS_H
#define LMP_SUSP_UTILS_H

#include "error.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <string>

namespace LAMMPS_NS {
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
