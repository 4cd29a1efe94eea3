/* lammps-susp: registration of the project's styles with LAMMPS's plugin loader.
 *
 * LAMMPS loads every file matching *plugin.so in the directories of LAMMPS_PLUGIN_PATH
 * and calls lammpsplugin_init() with the instance, the DSO handle and the registration
 * callback. The lammps_susp Python package puts its plugin directory on that path.
 */
#include "susp_plugin_api.h"

#include "lammps.h"
#include "pair_repulsion_exp.h"
#include "pair_sph_adami.h"

using namespace LAMMPS_NS;

#ifndef SUSP_LAMMPS_VERSION
#define SUSP_LAMMPS_VERSION nullptr
#endif

static Pair *sph_adami_creator(LAMMPS *lmp)
{
  return new PairSPHAdami(lmp);
}

static Pair *repulsion_exp_creator(LAMMPS *lmp)
{
  return new PairRepulsionExp(lmp);
}

static Pair *sph_adami_omp_creator(LAMMPS *lmp)
{
  return new PairSPHAdamiOMP(lmp);
}

static Pair *repulsion_exp_omp_creator(LAMMPS *lmp)
{
  return new PairRepulsionExpOMP(lmp);
}

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  auto register_plugin = (susp_regfunc) regfunc;
  susp_plugin_t plugin;

  plugin.version = SUSP_LAMMPS_VERSION;
  plugin.style = "pair";
  plugin.name = "sph/adami";
  plugin.info = "lammps-susp sph/adami: Wendland C4 SPH with Adami solid boundaries";
  plugin.author = "lammps-susp developers";
  plugin.creator.v1 = (susp_factory1 *) &sph_adami_creator;
  plugin.handle = handle;
  (*register_plugin)(&plugin, lmp);

  plugin.name = "repulsion/exp";
  plugin.info = "lammps-susp repulsion/exp: exponential contact repulsion between bodies";
  plugin.creator.v1 = (susp_factory1 *) &repulsion_exp_creator;
  (*register_plugin)(&plugin, lmp);

  // OpenMP variants, chosen by '-sf omp' or by name; threads from 'package omp N'
  plugin.name = "sph/adami/omp";
  plugin.info = "lammps-susp sph/adami/omp: sph/adami on OpenMP threads";
  plugin.creator.v1 = (susp_factory1 *) &sph_adami_omp_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.name = "repulsion/exp/omp";
  plugin.info = "lammps-susp repulsion/exp/omp: repulsion/exp on OpenMP threads";
  plugin.creator.v1 = (susp_factory1 *) &repulsion_exp_omp_creator;
  (*register_plugin)(&plugin, lmp);
}
