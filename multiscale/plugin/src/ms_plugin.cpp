/* ----------------------------------------------------------------------
   multiscale: plugin registration of pair style msgran and fix
   msgran/wall, with the layout of LAMMPS's documented lammpsplugin_t
   (Developer_plugins): version, style, name, info, author, creator, handle.
   The wheel ships no lammpsplugin.h, hence the project's own declaration.

   Written for the multiscale project; no LAMMPS source code is copied.
------------------------------------------------------------------------- */

#include "ms_granular.h"
#include "ms_wall.h"

#ifndef MSGRAN_LAMMPS_VERSION
#error "compile with -DMSGRAN_LAMMPS_VERSION='\"<version string of the LAMMPS that loads this>\"'"
#endif

using namespace LAMMPS_NS;

extern "C" {

typedef void *(msgran_factory1)(void *);
typedef void *(msgran_factory2)(void *, int, char **);

typedef struct {
  const char *version;
  const char *style;
  const char *name;
  const char *info;
  const char *author;
  union {
    msgran_factory1 *v1;
    msgran_factory2 *v2;
  } creator;
  void *handle;
} msgran_plugin_t;

typedef void (*msgran_register_t)(msgran_plugin_t *, void *);

void lammpsplugin_init(void *lmp, void *handle, void *regfunc);
}

static void *create_msgran(void *lmp)
{
  return static_cast<Pair *>(new multiscale::PairMSGranular(static_cast<LAMMPS *>(lmp)));
}

static void *create_msgran_wall(void *lmp, int argc, char **argv)
{
  return static_cast<Fix *>(new multiscale::FixMSGranWall(static_cast<LAMMPS *>(lmp), argc, argv));
}

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  auto reg = reinterpret_cast<msgran_register_t>(regfunc);
  msgran_plugin_t plugin;
  plugin.version = MSGRAN_LAMMPS_VERSION;
  plugin.style = "pair";
  plugin.name = "msgran";
  plugin.info = "msgran: granular JKR/Hertz + per-contact viscoelastic eta, Mindlin, SDS rolling/twisting";
  plugin.author = "the multiscale project";
  plugin.creator.v1 = &create_msgran;
  plugin.handle = handle;
  reg(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "msgran/wall";
  plugin.info = "msgran/wall: flat zplane wall with the msgran contact law";
  plugin.creator.v2 = &create_msgran_wall;
  reg(&plugin, lmp);
}
