/* ----------------------------------------------------------------------
   multiscale: fix msgran/wall (see ms_wall.h).

     fix ID group msgran/wall granular <normal> <damping> <tangential>
         [rolling sds k g mu] [twisting sds k g mu] [detach lammps|fixed_grip]
         zplane zlo NULL

   The lower face z = zlo of a flat, fixed, infinitely heavy and stiff-as-
   the-sphere wall (the wall is a sphere of infinite radius and mass:
   R* = R_i, m* = m_i, E* = E/(2(1 - nu^2)), G* = E/(4(2 - nu)(1 + nu)),
   contact point at the sphere's centre minus (z - zlo) along z, torque
   lever R_i), acting on the atoms of the group after the pair forces
   (post_force; not during energy minimization, like LAMMPS's wall/gran).
   The law (ms_law.cpp) is that of pair style msgran; with "damping
   viscoelastic" (or a flat table) and "detach lammps" the forces and
   torques are those of LAMMPS's "fix wall/gran granular" with the same words.

   History: each atom's wall contact (touch flag, eta chosen at first touch,
   tangential and rolling displacements, twisting angle) is kept in a
   per-atom array of its own fix property/atom (ID MSGRAN_WALL_<ID>), which
   migrates with the atom and is written to restart files; it is not
   advanced during the setup force evaluation of a run. After read_restart,
   defining the same fix ID again restores it.

   Written for the multiscale project; no LAMMPS source code is copied.
------------------------------------------------------------------------- */

#include "ms_wall.h"

#include "atom.h"
#include "domain.h"
#include "error.h"
#include "modify.h"
#include "update.h"
#include "utils.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>

using namespace LAMMPS_NS;
using namespace FixConst;

namespace multiscale {

FixMSGranWall::FixMSGranWall(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg)
{
  if (!atom->radius_flag || !atom->rmass_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "fix msgran/wall: needs per-atom radius, mass, omega and torque (atom_style sphere)");
  if (narg < 4 || std::strcmp(arg[3], "granular") != 0)
    error->all(FLERR, "fix msgran/wall: expected 'fix ID group msgran/wall granular <law> zplane zlo NULL'");
  int iwall = -1;
  for (int k = 4; k < narg; k++) {
    const char *w = arg[k];
    if (!std::strcmp(w, "zplane") || !std::strcmp(w, "xplane") || !std::strcmp(w, "yplane") ||
        !std::strcmp(w, "zcylinder") || !std::strcmp(w, "region")) {
      iwall = k;
      break;
    }
  }
  if (iwall < 0) error->all(FLERR, "fix msgran/wall: no wall given (only 'zplane zlo NULL' is supported)");
  if (std::strcmp(arg[iwall], "zplane") != 0)
    error->all(FLERR, "fix msgran/wall: wall style '{}' is not supported (only 'zplane zlo NULL')", arg[iwall]);
  if (iwall + 3 != narg)
    error->all(FLERR, "fix msgran/wall: 'zplane zlo NULL' must end the command (got {} words after zplane)",
               narg - iwall - 1);
  law.parse(lmp, 4, iwall, arg, true, "fix msgran/wall");

  char *end = nullptr;
  errno = 0;
  zlo = std::strtod(arg[iwall + 1], &end);
  if (end == arg[iwall + 1] || *end != '\0' || !std::isfinite(zlo))
    error->all(FLERR, "fix msgran/wall: zlo = '{}' must be a finite number (the lower wall's z)", arg[iwall + 1]);
  if (std::strcmp(arg[iwall + 2], "NULL") != 0)
    error->all(FLERR, "fix msgran/wall: zhi = '{}' is not supported: it must be NULL (a lower wall only)",
               arg[iwall + 2]);
  if (domain->zperiodic) error->all(FLERR, "fix msgran/wall: z must not be periodic for a zplane wall");

  history_fix = std::string("MSGRAN_WALL_") + id;
  history_name = std::string("msgran_wall_") + id;
}

/* ---------------------------------------------------------------------- */

void FixMSGranWall::post_constructor()
{
  // a new fix starts with no wall contacts; one recreated after read_restart gets its saved history back
  Fix *old = modify->get_fix_by_id(history_fix);
  if (!old)
    modify->add_fix(history_fix + " all property/atom d2_" + history_name + " " + std::to_string(SLOT_VALUES));
  int flag = -1, cols = -1;
  history_index = atom->find_custom(history_name.c_str(), flag, cols);
  if (history_index < 0 || flag != 1 || cols != SLOT_VALUES)
    error->all(FLERR, "fix msgran/wall: per-atom array d2_{} with {} columns not found", history_name.c_str(),
               SLOT_VALUES);
  if (old) {
    double **h = atom->darray[history_index];
    for (int i = 0; i < atom->nlocal; i++)
      for (int k = 0; k < SLOT_VALUES; k++) h[i][k] = 0.0;
  }
}

/* ---------------------------------------------------------------------- */

int FixMSGranWall::setmask()
{
  return POST_FORCE;
}

/* ---------------------------------------------------------------------- */

void FixMSGranWall::init()
{
  if (utils::strmatch(update->integrate_style, "^respa"))
    error->all(FLERR, "fix msgran/wall: run_style respa is not supported (use verlet)");
  int flag = -1, cols = -1;
  history_index = atom->find_custom(history_name.c_str(), flag, cols);
  if (history_index < 0 || flag != 1 || cols != SLOT_VALUES)
    error->all(FLERR, "fix msgran/wall: per-atom array d2_{} was removed (fix {} deleted?)", history_name.c_str(),
               history_fix.c_str());
}

/* ---------------------------------------------------------------------- */

void FixMSGranWall::setup(int vflag)
{
  post_force(vflag);
}

/* ---------------------------------------------------------------------- */

void FixMSGranWall::post_force(int /*vflag*/)
{
  const bool history_update = !update->setupflag;
  const double dt = update->dt;
  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  double **omega = atom->omega;
  double **torque = atom->torque;
  double *radius = atom->radius;
  double *rmass = atom->rmass;
  int *mask = atom->mask;
  double **hist = atom->darray[history_index];
  const double zero[3] = {0.0, 0.0, 0.0};
  const double whi = 1.0e20;    // no upper wall

  ContactGeometry g;
  double dx[3], fo[3], to[3];
  g.dx = dx;
  g.radj = 0.0;
  g.vj = zero;
  g.wj = zero;

  for (int i = 0; i < atom->nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    // signed distance from the nearer face (the upper one is at 1e20, never reached)
    const double del1 = x[i][2] - zlo;
    const double del2 = whi - x[i][2];
    dx[0] = dx[1] = 0.0;
    dx[2] = (del1 < del2) ? del1 : -del2;
    const double rsq = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
    double *h = hist[i];
    const bool was = h[0] != 0.0;
    if (!law.touching(rsq, radius[i], radius[i], was)) {
      for (int k = 0; k < SLOT_VALUES; k++) h[k] = 0.0;
      continue;
    }
    h[0] = 1.0;
    g.rsq = rsq;
    g.radi = radius[i];
    g.radsum = radius[i];
    g.reff = radius[i];
    g.meff = rmass[i];
    g.vi = v[i];
    g.wi = omega[i];
    law.compute(g, h + 1, !was, history_update, dt, fo, to);
    f[i][0] += fo[0];
    f[i][1] += fo[1];
    f[i][2] += fo[2];
    torque[i][0] += to[0];
    torque[i][1] += to[1];
    torque[i][2] += to[2];
  }
}

}    // namespace multiscale
