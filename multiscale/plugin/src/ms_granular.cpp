/* ----------------------------------------------------------------------
   multiscale: pair style msgran, a LAMMPS plugin (see ms_granular.h).

     pair_style msgran [K]
     pair_coeff * * <normal> <damping> <tangential> [rolling sds k g mu]
                    [twisting sds k g mu] [detach lammps|fixed_grip]
     comm_modify vel yes

   The law (equations and sources) is in ms_law.cpp. With "damping
   viscoelastic" (or a flat table) and "detach lammps" the forces and
   torques are those of LAMMPS's "pair_style granular" with the same words.

   Contact history: each atom carries K slots (partner atom ID, eta,
   tangential displacement (3), rolling displacement (3), twisting angle)
   in a per-atom array of a "fix property/atom ... ghost yes" the pair style
   creates itself, so the slots migrate with their atom between MPI ranks.
   The neighbour list is FULL: a pair of atoms owned by this rank is
   evaluated once (by the lower atom ID) and writes both atoms' forces,
   torques and slots; a pair with a ghost atom is evaluated from each side
   on the rank that owns that side, which writes its own atom only (no
   reverse communication). Slots are rebuilt every time forces are
   computed. Both evaluations of a pair give the same results and keep
   mirrored copies: every quantity used is
   (anti)symmetric in i and j bit for bit (n, v_r, v_tr and the tangential
   displacement change sign, the rolling velocity v_rl, the twist rate and
   their histories do not), so the tangential copies stay exact negatives
   and the rolling/twisting copies exactly equal.

   Differences from LAMMPS's pair granular (by design): LAMMPS keeps one
   history per pair and, when a neighbour-list rebuild swaps which atom is
   "i", transfers it with all signs flipped; for the rolling and twisting
   displacements (symmetric quantities) that flip is not physical and is not
   reproduced here, so runs with rolling/twisting agree with LAMMPS until
   LAMMPS swaps a rolling/twisting contact's order.

   Restart: the slots live in a fix property/atom (ID MSGRAN_HISTORY_K<K>),
   whose per-atom values LAMMPS writes to restart files; after read_restart,
   giving the same "pair_style msgran K" and pair_coeff again recreates the
   fix with the same ID at the next run and LAMMPS restores the slots into
   it (tested: the run continues bit for bit as a split run). The pair
   style and its coefficients are not in the restart file (restartinfo =
   0): without pair_style msgran again there is no pair force at all; with
   another K the saved slots are not read (LAMMPS warns that fix
   MSGRAN_HISTORY_K<old K> was not re-specified) and contacts start anew.

   Written for the multiscale project; no LAMMPS source code is copied.
------------------------------------------------------------------------- */

#include "ms_granular.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "fix.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "update.h"
#include "utils.h"

#include <mpi.h>

#include <cmath>
#include <string>

using namespace LAMMPS_NS;

namespace {

// fix that holds the slots (its ID names the slot count K, so that a restart file written with another K is never
// read into slots of a different layout: LAMMPS then warns that the fix was not re-specified and the run starts
// without history), and the name of its per-atom array (d2_<name>)
std::string fix_id(int nslot)
{
  return "MSGRAN_HISTORY_K" + std::to_string(nslot);
}
const char *const ARRAY_NAME = "msgran_history";
constexpr int MAX_SLOTS = 4096;

}    // namespace

namespace multiscale {

/* ---------------------------------------------------------------------- */

PairMSGranular::PairMSGranular(LAMMPS *lmp) : Pair(lmp)
{
  single_enable = 0;              // no single(): not needed by the project
  restartinfo = 0;                // coefficients are not written to restart files
  one_coeff = 1;                  // one law for every type pair: pair_coeff * * only
  no_virial_fdotr_compute = 1;    // the virial is tallied pair by pair (full list)
  beyond_contact = 1;             // JKR contacts persist in tension
  comm_forward = 0;               // nothing to communicate: forces on owned atoms only
  comm_reverse = 0;
}

/* ---------------------------------------------------------------------- */

PairMSGranular::~PairMSGranular()
{
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
  }
  // the slots belong to this pair style: remove them with it
  if (modify && modify->get_fix_by_id(fix_id(nslot))) modify->delete_fix(fix_id(nslot));
}

/* ---------------------------------------------------------------------- */

void PairMSGranular::allocate()
{
  allocated = 1;
  const int n = atom->ntypes + 1;
  memory->create(setflag, n, n, "pair:setflag");
  memory->create(cutsq, n, n, "pair:cutsq");
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) setflag[i][j] = 0;
}

/* ----------------------------------------------------------------------
   pair_style msgran [K]
------------------------------------------------------------------------- */

void PairMSGranular::settings(int narg, char **arg)
{
  if (narg > 1)
    error->all(FLERR, "msgran: pair_style msgran takes at most one argument, the slot count K (got {})",
               narg);
  int k = 16;
  if (narg == 1) k = utils::inumeric(FLERR, arg[0], false, lmp);
  if (k < 1 || k > MAX_SLOTS)
    error->all(FLERR, "msgran: slot count K = {} must be an integer in [1, {}]", k, MAX_SLOTS);
  if (k != nslot && modify->get_fix_by_id(fix_id(nslot))) {
    // the slot array has the old width: drop it (and any contact history) and rebuild it at init
    modify->delete_fix(fix_id(nslot));
    history_index = -1;
  }
  nslot = k;
}

/* ----------------------------------------------------------------------
   pair_coeff * * <granular words>
------------------------------------------------------------------------- */

void PairMSGranular::coeff(int narg, char **arg)
{
  if (narg < 2 || std::string(arg[0]) != "*" || std::string(arg[1]) != "*")
    error->all(FLERR, "msgran: only 'pair_coeff * * <law>' is allowed (one law for every type pair)");
  if (narg < 3) error->all(FLERR, "msgran: pair_coeff * * needs a law (jkr ... | hertz/material ...)");
  if (!allocated) allocate();
  law.parse(lmp, 2, narg, arg, false, "msgran: pair_coeff");
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) setflag[i][j] = 1;
}

/* ---------------------------------------------------------------------- */

void PairMSGranular::init_style()
{
  if (!atom->radius_flag || !atom->rmass_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "msgran: needs per-atom radius, mass, omega and torque (atom_style sphere)");
  if (!comm->ghost_velocity)
    error->all(FLERR, "msgran: needs the velocities of ghost atoms: use comm_modify vel yes");

  // the per-atom slots: created once, kept across runs (they hold the contacts)
  const int width = SLOT_VALUES * nslot;
  const std::string id = fix_id(nslot);
  if (!modify->get_fix_by_id(id))
    modify->add_fix(id + " all property/atom d2_" + ARRAY_NAME + " " + std::to_string(width) + " ghost yes");
  int flag = -1, cols = -1;
  history_index = atom->find_custom(ARRAY_NAME, flag, cols);
  if (history_index < 0 || flag != 1 || cols != width)
    error->all(FLERR, "msgran: per-atom array d2_{} with {} columns not found (another fix redefined it, or "
               "a restart file was written with another slot count K?)", ARRAY_NAME, width);
  fresh.clear();

  neighbor->add_request(this, NeighConst::REQ_FULL);

  // largest radius now: the cutoff must reach two such spheres pulled apart to the pull-off distance
  double local = 0.0;
  for (int i = 0; i < atom->nlocal; i++) local = std::fmax(local, atom->radius[i]);
  MPI_Allreduce(&local, &maxrad, 1, MPI_DOUBLE, MPI_MAX, world);
}

/* ---------------------------------------------------------------------- */

double PairMSGranular::init_one(int /*i*/, int /*j*/)
{
  if (!law.defined()) error->all(FLERR, "msgran: pair_coeff * * <law> was not given");
  if (!(maxrad > 0.0))
    error->all(FLERR, "msgran: no atom has a radius > 0 at init: create the spheres before the run");
  // a contact between the two largest spheres lasts until r = 2 R_max + detach distance (R* = R_max / 2)
  max_reach = law.detach_distance(0.5 * maxrad);
  return 2.0 * maxrad + max_reach;
}

/* ---------------------------------------------------------------------- */

void PairMSGranular::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);

  // LAMMPS does not advance contact history during the setup force evaluation of a run
  const bool history_update = !update->setupflag;
  const double dt = update->dt;

  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  double **omega = atom->omega;
  double **torque = atom->torque;
  double *radius = atom->radius;
  double *rmass = atom->rmass;
  tagint *tag = atom->tag;
  double **slots = atom->darray[history_index];
  const int nlocal = atom->nlocal;
  const int width = SLOT_VALUES * nslot;

  const int inum = list->inum;
  int *ilist = list->ilist;
  int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;

  // the new slots of every owned atom, filled as contacts are evaluated, copied over the old ones at the end
  if (static_cast<int>(fresh.size()) < nlocal * width) fresh.resize(static_cast<size_t>(nlocal) * width);
  count.assign(nlocal, 0);

  ContactGeometry g;
  double dx[3], fo[3], to[3], tj[3];
  g.dx = dx;

  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const double *old = slots[i];
    const int *jlist = firstneigh[i];

    for (int jj = 0; jj < numneigh[i]; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      // a pair of owned atoms is evaluated once, by the lower ID, for both; a pair with a ghost from each side
      const bool both = j < nlocal;
      if (both && tag[j] < tag[i]) continue;
      dx[0] = x[i][0] - x[j][0];
      dx[1] = x[i][1] - x[j][1];
      dx[2] = x[i][2] - x[j][2];
      const double rsq = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
      const double radsum = radius[i] + radius[j];
      const double far = radsum + max_reach;
      if (rsq >= far * far) continue;    // beyond the longest reach of any contact
      const double reff = radius[i] * radius[j] / radsum;

      // was this pair in contact at the last force evaluation?
      const double partner = static_cast<double>(tag[j]);
      int slot = -1;
      for (int k = 0; k < nslot; k++)
        if (old[SLOT_VALUES * k] == partner) {
          slot = k;
          break;
        }
      if (!law.touching(rsq, radsum, reff, slot >= 0)) continue;

      if (count[i] == nslot || (both && count[j] == nslot))
        error->one(FLERR, "msgran: atom {} touches more than {} spheres at once; raise K in pair_style msgran K",
                   count[i] == nslot ? tag[i] : tag[j], nslot);
      double *s = &fresh[static_cast<size_t>(i) * width + SLOT_VALUES * count[i]++];
      s[0] = partner;
      if (slot >= 0)
        for (int k = 1; k < SLOT_VALUES; k++) s[k] = old[SLOT_VALUES * slot + k];
      else
        for (int k = 1; k < SLOT_VALUES; k++) s[k] = 0.0;

      g.rsq = rsq;
      g.radi = radius[i];
      g.radj = radius[j];
      g.radsum = radsum;
      g.reff = reff;
      g.meff = rmass[i] * rmass[j] / (rmass[i] + rmass[j]);
      g.vi = v[i];
      g.vj = v[j];
      g.wi = omega[i];
      g.wj = omega[j];
      law.compute(g, s + 1, slot < 0, history_update, dt, fo, to, both ? tj : nullptr);

      f[i][0] += fo[0];
      f[i][1] += fo[1];
      f[i][2] += fo[2];
      torque[i][0] += to[0];
      torque[i][1] += to[1];
      torque[i][2] += to[2];
      if (both) {
        // j's copy: what j's own evaluation would store (tangential displacement negated, the rest equal)
        double *sj = &fresh[static_cast<size_t>(j) * width + SLOT_VALUES * count[j]++];
        sj[0] = static_cast<double>(tag[i]);
        sj[1] = s[1];
        for (int k = 2; k < 5; k++) sj[k] = -s[k];
        for (int k = 5; k < SLOT_VALUES; k++) sj[k] = s[k];
        f[j][0] -= fo[0];
        f[j][1] -= fo[1];
        f[j][2] -= fo[2];
        torque[j][0] += tj[0];
        torque[j][1] += tj[1];
        torque[j][2] += tj[2];
        if (evflag) ev_tally_xyz(i, j, nlocal, 1, 0.0, 0.0, fo[0], fo[1], fo[2], dx[0], dx[1], dx[2]);
      } else if (evflag) {
        ev_tally_xyz_full(i, 0.0, 0.0, fo[0], fo[1], fo[2], dx[0], dx[1], dx[2]);
      }
    }
  }

  // every owned atom's contacts now; the rest of its slots are emptied
  for (int i = 0; i < nlocal; i++) {
    double *old = slots[i];
    const double *s = &fresh[static_cast<size_t>(i) * width];
    const int used = SLOT_VALUES * count[i];
    for (int k = 0; k < used; k++) old[k] = s[k];
    for (int k = used; k < width; k++) old[k] = 0.0;
  }
}

}    // namespace multiscale
