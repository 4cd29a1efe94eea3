/* lammps-susp: declaration of the LAMMPS plugin interface.
 *
 * The PyPI LAMMPS wheel does not ship lammpsplugin.h, so the registration record and the
 * two function types that LAMMPS's plugin loader (src/PLUGIN/plugin.cpp) expects are declared
 * here. The layout must match the one LAMMPS was built with: version, style, name, info,
 * author, a union of the two creator signatures, and the DSO handle, in that order.
 */
#ifndef LMP_SUSP_PLUGIN_API_H
#define LMP_SUSP_PLUGIN_API_H

extern "C" {
typedef void *(susp_factory1)(void *lmp);                         // pair, bond, command ...
typedef void *(susp_factory2)(void *lmp, int narg, char **arg);   // fix, compute, region

typedef struct {
  const char *version;
  const char *style;
  const char *name;
  const char *info;
  const char *author;
  union {
    susp_factory1 *v1;
    susp_factory2 *v2;
  } creator;
  void *handle;
} susp_plugin_t;

typedef void (*susp_regfunc)(susp_plugin_t *, void *);

void lammpsplugin_init(void *lmp, void *handle, void *regfunc);
}

#endif
