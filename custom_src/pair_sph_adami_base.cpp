/* ----------------------------------------------------------------------
   lammps-susp: pair style sph/adami, parameters and type tables shared by the CPU and
   KOKKOS versions (pair_sph_adami_base.h)
------------------------------------------------------------------------- */

#include "pair_sph_adami_base.h"
#include "susp_utils.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "memory.h"

#include <algorithm>
#include <cstring>

using namespace LAMMPS_NS;
using namespace SPHAdamiModel;

static const char *const STYLE = "sph/adami";
static const char *const KEYWORDS[] = {"rho0",  "c",     "mu",    "cutoff", "p0",       "gravity",
                                       "fluid", "solid", "rigid", "simd",   "transport",
                                       "viscous"};
static const char *const KEYWORD_LIST =
    "rho0, c, mu, cutoff, p0, gravity, fluid, solid, rigid, simd, transport, viscous";

static bool is_keyword(const char *s)
{
  for (const char *k : KEYWORDS)
    if (strcmp(s, k) == 0) return true;
  return false;
}

/* ---------------------------------------------------------------------- */

PairSPHAdamiBase::PairSPHAdamiBase(LAMMPS *lmp) :
    Pair(lmp), rho0(0.0), soundspeed(0.0), p0(0.0), mu_default(0.0), cut(0.0), tait_b(0.0),
    kernel(), rigid(0), transport_p(0.0), simd_request(1), visc_beta(0.0), specs(new TypeSpecs), kind(nullptr),
    mu_type(nullptr), mu_ij(nullptr), have_solid(0), uniform_mu(1), mu_uniform(0.0), fraction_on_demand(0),
    fraction_flag(0)
{
  gravity[0] = gravity[1] = gravity[2] = 0.0;
  single_enable = 0;
  restartinfo = 0;
  manybody_flag = 1;
}

PairSPHAdamiBase::~PairSPHAdamiBase()
{
  if (copymode) return;
  delete specs;
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
    memory->destroy(mu_ij);
    delete[] kind;
    delete[] mu_type;
  }
}

/* ----------------------------------------------------------------------
   pair_style sph/adami keyword value ...
------------------------------------------------------------------------- */

void PairSPHAdamiBase::settings(int narg, char **arg)
{
  if (narg == 0)
    error->all(FLERR, "Pair style sph/adami: missing arguments (keywords: {})", KEYWORD_LIST);

  bool seen_rho0 = false, seen_c = false, seen_mu = false, seen_cut = false;
  specs->fluid.clear();
  specs->solid.clear();
  p0 = 0.0;
  rigid = 0;
  transport_p = 0.0;
  simd_request = 1;
  visc_beta = 0.0;
  gravity[0] = gravity[1] = gravity[2] = 0.0;

  auto number = [&](const char *name, const char *value, bool positive) {
    return SuspUtils::numeric(lmp, STYLE, name, value, positive);
  };
  int iarg = 0;
  while (iarg < narg) {
    const char *key = arg[iarg];
    auto need = [&](int n) {
      if (iarg + n >= narg)
        error->all(FLERR, "Pair style sph/adami: keyword {} needs {} value(s)", key, n);
    };
    if (strcmp(key, "rho0") == 0) {
      need(1);
      rho0 = number("rho0", arg[iarg + 1], true);
      seen_rho0 = true;
      iarg += 2;
    } else if (strcmp(key, "c") == 0) {
      need(1);
      soundspeed = number("c", arg[iarg + 1], true);
      seen_c = true;
      iarg += 2;
    } else if (strcmp(key, "mu") == 0) {
      need(1);
      mu_default = number("mu", arg[iarg + 1], true);
      seen_mu = true;
      iarg += 2;
    } else if (strcmp(key, "cutoff") == 0) {
      need(1);
      cut = number("cutoff", arg[iarg + 1], true);
      seen_cut = true;
      iarg += 2;
    } else if (strcmp(key, "p0") == 0) {
      need(1);
      p0 = number("p0", arg[iarg + 1], false);
      if (p0 < 0.0)
        error->all(FLERR, "Pair style sph/adami: p0 must be >= 0, got {}", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(key, "transport") == 0) {
      need(1);
      transport_p = number("transport", arg[iarg + 1], false);
      if (transport_p < 0.0)
        error->all(FLERR, "Pair style sph/adami: transport (the transport velocity's background "
                   "pressure) must be >= 0, got {}", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(key, "viscous") == 0) {
      need(1);
      if (strcmp(arg[iarg + 1], "morris") == 0) {
        visc_beta = 0.0;
      } else if (strcmp(arg[iarg + 1], "central") == 0) {
        visc_beta = 1.0;
      } else if (strcmp(arg[iarg + 1], "mixed") == 0) {
        need(2);
        visc_beta = number("viscous mixed", arg[iarg + 2], false);
        if (!(visc_beta >= 0.0 && visc_beta <= 1.0))
          error->all(FLERR, "Pair style sph/adami: viscous mixed (the central part beta) must "
                     "be in [0, 1], got {}", arg[iarg + 2]);
        iarg += 1;
      } else {
        error->all(FLERR, "Pair style sph/adami: viscous must be morris, central or mixed BETA, "
                   "got {}", arg[iarg + 1]);
      }
      iarg += 2;
    } else if (strcmp(key, "gravity") == 0) {
      need(3);
      for (int k = 0; k < 3; k++) gravity[k] = number("gravity", arg[iarg + 1 + k], false);
      iarg += 4;
    } else if (strcmp(key, "simd") == 0 || strcmp(key, "rigid") == 0) {
      need(1);
      const int value = SuspUtils::logical(lmp, STYLE, key, arg[iarg + 1]);
      (key[0] == 's' ? simd_request : rigid) = value;
      iarg += 2;
    } else if (strcmp(key, "fluid") == 0 || strcmp(key, "solid") == 0) {
      auto &spec = (key[0] == 'f') ? specs->fluid : specs->solid;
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
  if (specs->fluid.empty()) error->all(FLERR, "Pair style sph/adami: missing keyword fluid");

  tait_b = rho0 * soundspeed * soundspeed / 7.0;
  kernel = make_kernel(cut);
  cutforce = cut;

  if (allocated) resolve_types();
}

/* ----------------------------------------------------------------------
   turn the fluid/solid type ranges into a per-type kind
------------------------------------------------------------------------- */

void PairSPHAdamiBase::resolve_types()
{
  const int ntypes = atom->ntypes;
  for (int t = 1; t <= ntypes; t++) kind[t] = -1;
  have_solid = 0;

  auto apply = [&](const std::vector<std::string> &spec, int k, const char *name) {
    for (const auto &s : spec) {
      int lo, hi;
      utils::bounds(FLERR, s, 1, ntypes, lo, hi, nullptr);    // -1: not a number or range
      if (lo == -1 && hi == -1)
        error->all(FLERR, "Pair style sph/adami: {} type '{}' is not an atom type or range",
                   name, s);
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
  apply(specs->fluid, FLUID, "fluid");
  apply(specs->solid, SOLID, "solid");
}

/* ---------------------------------------------------------------------- */

void PairSPHAdamiBase::allocate()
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

void PairSPHAdamiBase::coeff(int narg, char **arg)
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
    mu_new = SuspUtils::numeric(lmp, STYLE, "viscosity", arg[3], true);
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

/* ----------------------------------------------------------------------
   the checks every version makes; the neighbour list is requested by each version
------------------------------------------------------------------------- */

void PairSPHAdamiBase::init_style()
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
  uniform_mu = 1;
  mu_uniform = -1.0;
  for (int t = 1; t <= atom->ntypes; t++) {
    if (kind[t] != FLUID) continue;
    if (mu_uniform < 0.0) mu_uniform = mu_type[t];
    if (mu_type[t] != mu_uniform) uniform_mu = 0;
  }
}

/* ---------------------------------------------------------------------- */

double PairSPHAdamiBase::init_one(int i, int j)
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

void *PairSPHAdamiBase::extract(const char *name, int &dim)
{
  dim = 0;
  if (strcmp(name, "rho0") == 0) return (void *) &rho0;
  if (strcmp(name, "c") == 0) return (void *) &soundspeed;
  if (strcmp(name, "p0") == 0) return (void *) &p0;
  if (strcmp(name, "mu") == 0) return (void *) &mu_default;
  if (strcmp(name, "cutoff") == 0) return (void *) &cut;
  if (strcmp(name, "transport") == 0) return (void *) &transport_p;
  // fix pair with solid_fraction 1 sets this flag on its steps (and clears it after): the
  // fluid atoms' solid fraction is then computed on those steps only
  if (strcmp(name, "solid_fraction_flag") == 0) {
    fraction_on_demand = 1;
    return (void *) &fraction_flag;
  }
  return nullptr;
}
