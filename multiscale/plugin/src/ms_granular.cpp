/* ----------------------------------------------------------------------
   multiscale: pair style msgran, a LAMMPS plugin (see ms_granular.h).

     pair_style msgran [K]
     pair_coeff * * E nu gamma N v_1 eta_1 ... v_N eta_N
     comm_modify vel yes

   Normal force between two spheres i, j in contact (Johnson, Kendall &
   Roberts, Proc. R. Soc. A 324 (1971) 301; Johnson, Contact Mechanics,
   1985, sec. 5.5), with R* = R_i R_j / (R_i + R_j), E* = E / (2 (1 - nu^2))
   (identical spheres), w = 2 gamma the work of adhesion, a the contact
   radius and delta = R_i + R_j - r the overlap:

     delta(a) = a^2 / R* - sqrt(2 pi w a / E*)
     F_el(a)  = 4 E* a^3 / (3 R*) - sqrt(8 pi w E* a^3)
     F_n      = F_el(a) - eta * m* * a * v_n          (positive = repulsion)

   with m* = m_i m_j / (m_i + m_j) and v_n the normal component of the
   relative velocity v_i - v_j. This is the law of LAMMPS's
   "pair granular jkr ... damping viscoelastic tangential linear_nohistory
   0 0" (same touch and pull-off rule: a new contact forms at delta > 0, an
   existing one lasts while delta > -delta_c with
   delta_c = (3 pi^2 gamma^2 R* / (16 E*^2))^(1/3)); the difference is eta:
   here each contact takes eta = table(|v_n|) at its first step of contact
   (linear in ln|v_n| between the entries, held at the end values outside
   them) and keeps it until the contact breaks. No tangential force, no
   rolling or twisting resistance, no torque (F_n acts through the centres).

   Contact history: each atom carries K slots (partner atom ID, eta) in a
   per-atom array of a "fix property/atom" the pair style creates itself,
   so the slots migrate with their atom between MPI ranks. The neighbour
   list is FULL: every pair is seen from both sides, each side writes the
   force on its own (owned) atom only and rebuilds that atom's slots every
   time forces are computed. Both sides make the same decisions because
   every quantity used is symmetric in i and j bit for bit.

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
#include "utils.h"

#include <mpi.h>

#include <cmath>
#include <string>

#ifndef MSGRAN_LAMMPS_VERSION
#error "compile with -DMSGRAN_LAMMPS_VERSION='\"<version string of the LAMMPS that loads this>\"'"
#endif

using namespace LAMMPS_NS;

namespace {

constexpr double PI = 3.14159265358979323846;
// fix that holds the slots, and the name of its per-atom array (d2_<name>)
const char *const FIX_ID = "MSGRAN_HISTORY";
const char *const ARRAY_NAME = "msgran_history";
constexpr int VALUES_PER_SLOT = 2;    // partner atom ID (stored as a double; 0 = empty), eta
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
  if (modify && modify->get_fix_by_id(FIX_ID)) modify->delete_fix(FIX_ID);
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
  if (k != nslot && modify->get_fix_by_id(FIX_ID)) {
    // the slot array has the old width: drop it (and any contact history) and rebuild it at init
    modify->delete_fix(FIX_ID);
    history_index = -1;
  }
  nslot = k;
}

/* ----------------------------------------------------------------------
   pair_coeff * * E nu gamma N v_1 eta_1 ... v_N eta_N
------------------------------------------------------------------------- */

void PairMSGranular::coeff(int narg, char **arg)
{
  if (narg < 8)
    error->all(FLERR, "msgran: pair_coeff * * needs E nu gamma N v_1 eta_1 ... v_N eta_N (got {} words)",
               narg);
  if (!allocated) allocate();

  const double e = utils::numeric(FLERR, arg[2], false, lmp);
  const double nu = utils::numeric(FLERR, arg[3], false, lmp);
  const double g = utils::numeric(FLERR, arg[4], false, lmp);
  const int n = utils::inumeric(FLERR, arg[5], false, lmp);
  if (!(std::isfinite(e) && e > 0.0))
    error->all(FLERR, "msgran: Young's modulus E = {} must be a finite number > 0", arg[2]);
  if (!(nu > -1.0 && nu < 0.5))
    error->all(FLERR, "msgran: Poisson ratio nu = {} must be in (-1, 0.5)", arg[3]);
  if (!(std::isfinite(g) && g > 0.0))
    error->all(FLERR, "msgran: surface energy gamma = {} must be a finite number > 0", arg[4]);
  if (n < 1) error->all(FLERR, "msgran: table length N = {} must be at least 1", n);
  if (narg != 6 + 2 * n)
    error->all(FLERR, "msgran: a table of N = {} entries needs {} numbers (v_i eta_i pairs) after N, got {}",
               n, 2 * n, narg - 6);

  std::vector<double> v(n), eta(n);
  for (int i = 0; i < n; i++) {
    v[i] = utils::numeric(FLERR, arg[6 + 2 * i], false, lmp);
    eta[i] = utils::numeric(FLERR, arg[7 + 2 * i], false, lmp);
    if (!(std::isfinite(v[i]) && v[i] > 0.0))
      error->all(FLERR, "msgran: table speed v_{} = {} must be a finite number > 0", i + 1, arg[6 + 2 * i]);
    if (i > 0 && !(v[i] > v[i - 1]))
      error->all(FLERR, "msgran: table speeds must be strictly increasing (v_{} = {} after v_{} = {})", i + 1,
                 arg[6 + 2 * i], i, arg[4 + 2 * i]);
    if (!(std::isfinite(eta[i]) && eta[i] >= 0.0))
      error->all(FLERR, "msgran: table damping eta_{} = {} must be a finite number >= 0", i + 1,
                 arg[7 + 2 * i]);
  }

  youngs = e;
  poisson = nu;
  gamma = g;
  emix = e / (2.0 * (1.0 - nu * nu));    // 1/E* = (1 - nu^2)/E + (1 - nu^2)/E
  speeds = v;
  etas = eta;
  log_speeds.resize(n);
  for (int i = 0; i < n; i++) log_speeds[i] = std::log(v[i]);
  have_coeff = true;

  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) setflag[i][j] = 1;
}

/* ---------------------------------------------------------------------- */

void PairMSGranular::init_style()
{
  if (!atom->radius_flag || !atom->rmass_flag)
    error->all(FLERR, "msgran: needs per-atom radius and mass (atom_style sphere)");
  if (!comm->ghost_velocity)
    error->all(FLERR, "msgran: needs the velocities of ghost atoms: use comm_modify vel yes");

  // the per-atom slots: created once, kept across runs (they hold the contacts)
  if (!modify->get_fix_by_id(FIX_ID))
    modify->add_fix(fmt::format("{} all property/atom d2_{} {} ghost yes", FIX_ID, ARRAY_NAME,
                                VALUES_PER_SLOT * nslot));
  int flag = -1, cols = -1;
  history_index = atom->find_custom(ARRAY_NAME, flag, cols);
  if (history_index < 0 || flag != 1 || cols != VALUES_PER_SLOT * nslot)
    error->all(FLERR, "msgran: per-atom array d2_{} with {} columns not found (another fix redefined it?)",
               ARRAY_NAME, VALUES_PER_SLOT * nslot);
  fresh.assign(VALUES_PER_SLOT * nslot, 0.0);

  neighbor->add_request(this, NeighConst::REQ_FULL);

  // largest radius now: the cutoff must reach two such spheres pulled apart to the pull-off distance
  double local = 0.0;
  for (int i = 0; i < atom->nlocal; i++) local = std::fmax(local, atom->radius[i]);
  MPI_Allreduce(&local, &maxrad, 1, MPI_DOUBLE, MPI_MAX, world);
}

/* ---------------------------------------------------------------------- */

double PairMSGranular::init_one(int /*i*/, int /*j*/)
{
  if (!have_coeff) error->all(FLERR, "msgran: pair_coeff * * E nu gamma N ... was not given");
  if (!(maxrad > 0.0))
    error->all(FLERR, "msgran: no atom has a radius > 0 at init: create the spheres before the run");
  // a contact between the two largest spheres lasts until r = 2 R_max + delta_c(R* = R_max / 2)
  return 2.0 * maxrad + pulloff_distance(0.5 * maxrad);
}

/* ----------------------------------------------------------------------
   pull-off distance delta_c > 0: a contact breaks when the overlap falls
   to -delta_c, the overlap at which the JKR force (load control) reaches
   -3/2 pi w R*: delta_c = (3 pi^2 gamma^2 R* / (16 E*^2))^(1/3)
------------------------------------------------------------------------- */

double PairMSGranular::pulloff_distance(double reff) const
{
  return std::cbrt(3.0 * PI * PI * gamma * gamma * reff / (16.0 * emix * emix));
}

/* ----------------------------------------------------------------------
   contact radius a on the stable JKR branch at overlap delta, dR = delta R*.

   From delta = a^2/R* - 2 sqrt(pi gamma a / E*) (w = 2 gamma):
     a^2 - dR = c sqrt(a),  c = 2 R* sqrt(pi gamma / E*),
   squared: the quartic  a^4 - 2 dR a^2 - c^2 a + dR^2 = 0.
   Ferrari: with m a root of the resolvent cubic m^3 - 2 dR m^2 - c^4/8 = 0
   the quartic factors as (a^2 - dR + m)^2 = 2m (a + c^2/(4m))^2, and the
   root wanted (the largest) is
     a = ( sqrt(2m) + sqrt(4 dR - 2m + 2 c^2 / sqrt(2m)) ) / 2.
   The cubic, shifted m = y + 2 dR/3, reads y^3 + P y + Q = 0 with
   P = -4 dR^2/3, Q = -(A + B), A = 16 dR^3/27, B = c^4/8; Cardano:
     y = s + (4 dR^2/9) / s,  s = cbrt((A + B)/2 + sqrt(B (2A + B) / 4)),
   real on the whole stable branch (2A + B >= 0 down to an overlap of
   -3^(2/3) delta_c, beyond the pull-off distance). Negative radicands
   from round-off are clamped to zero.
------------------------------------------------------------------------- */

double PairMSGranular::contact_radius(double reff, double dR) const
{
  const double c2 = 4.0 * PI * gamma * reff * reff / emix;    // c^2
  const double b = 0.125 * c2 * c2;                           // B = c^4 / 8
  const double a3 = (16.0 / 27.0) * dR * dR * dR;             // A
  const double disc = std::fmax(0.0, 0.25 * b * (2.0 * a3 + b));
  const double s = std::cbrt(0.5 * (a3 + b) + std::sqrt(disc));
  const double m = s + (4.0 / 9.0) * dR * dR / s + (2.0 / 3.0) * dR;
  const double root2m = std::sqrt(std::fmax(0.0, 2.0 * m));
  const double inner = std::fmax(0.0, 4.0 * dR - 2.0 * m + 2.0 * c2 / root2m);
  return 0.5 * (root2m + std::sqrt(inner));
}

/* ----------------------------------------------------------------------
   eta(u): table value at closing speed u, linear in ln u between entries,
   held at eta_1 for u <= v_1 (u = 0 included) and at eta_N for u >= v_N
------------------------------------------------------------------------- */

double PairMSGranular::eta_at(double u) const
{
  const int n = static_cast<int>(speeds.size());
  if (!(u > speeds[0])) return etas[0];
  if (u >= speeds[n - 1]) return etas[n - 1];
  int k = 0;
  while (u >= speeds[k + 1]) k++;    // speeds[k] <= u < speeds[k+1]
  const double t = (std::log(u) - log_speeds[k]) / (log_speeds[k + 1] - log_speeds[k]);
  return etas[k] + t * (etas[k + 1] - etas[k]);
}

/* ---------------------------------------------------------------------- */

void PairMSGranular::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);

  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  double *radius = atom->radius;
  double *rmass = atom->rmass;
  tagint *tag = atom->tag;
  double **slots = atom->darray[history_index];
  const int width = VALUES_PER_SLOT * nslot;

  const int inum = list->inum;
  int *ilist = list->ilist;
  int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;

  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    double *old = slots[i];
    int nnew = 0;
    const int *jlist = firstneigh[i];

    for (int jj = 0; jj < numneigh[i]; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double dx = x[i][0] - x[j][0];
      const double dy = x[i][1] - x[j][1];
      const double dz = x[i][2] - x[j][2];
      const double rsq = dx * dx + dy * dy + dz * dz;
      const double radsum = radius[i] + radius[j];
      const double reff = radius[i] * radius[j] / radsum;

      // was this pair in contact at the last force evaluation?
      const double partner = static_cast<double>(tag[j]);
      int slot = -1;
      for (int k = 0; k < nslot; k++)
        if (old[VALUES_PER_SLOT * k] == partner) {
          slot = k;
          break;
        }

      // touch rule: a new contact needs overlap > 0, an existing one lasts while overlap > -delta_c
      const double reach = (slot >= 0) ? radsum + pulloff_distance(reff) : radsum;
      if (!(rsq < reach * reach)) continue;

      const double r = std::sqrt(rsq);
      const double rinv = 1.0 / r;
      const double nx = dx * rinv, ny = dy * rinv, nz = dz * rinv;
      const double delta = radsum - r;

      // normal component of the relative velocity, < 0 while the spheres close. Projected on the current
      // normal, as LAMMPS 22 Jul 2025 (the wheel) does and as the tests check; newer LAMMPS sources project on
      // the normal at the half step, x - v dt/2 (it differs only for oblique contacts): follow them here.
      const double vn = (v[i][0] - v[j][0]) * nx + (v[i][1] - v[j][1]) * ny + (v[i][2] - v[j][2]) * nz;

      // eta: chosen at the first step of contact from the closing speed, then kept
      const double eta = (slot >= 0) ? old[VALUES_PER_SLOT * slot + 1] : eta_at(std::fabs(vn));
      if (nnew == nslot)
        error->one(FLERR, "msgran: atom {} touches more than {} spheres at once; raise K in pair_style msgran K",
                   tag[i], nslot);
      fresh[VALUES_PER_SLOT * nnew] = partner;
      fresh[VALUES_PER_SLOT * nnew + 1] = eta;
      nnew++;

      const double a = contact_radius(reff, delta * reff);
      const double elastic = 4.0 * emix * a * a * a / (3.0 * reff) -
          4.0 * std::sqrt(PI * gamma * emix * a * a * a);    // sqrt(8 pi w E* a^3), w = 2 gamma
      const double meff = rmass[i] * rmass[j] / (rmass[i] + rmass[j]);
      const double fn = elastic - eta * meff * a * vn;

      const double fx = fn * nx, fy = fn * ny, fz = fn * nz;
      f[i][0] += fx;
      f[i][1] += fy;
      f[i][2] += fz;
      if (evflag) ev_tally_xyz_full(i, 0.0, 0.0, fx, fy, fz, dx, dy, dz);
    }

    // this atom's contacts now; the rest of its slots are emptied
    for (int k = 0; k < VALUES_PER_SLOT * nnew; k++) old[k] = fresh[k];
    for (int k = VALUES_PER_SLOT * nnew; k < width; k++) old[k] = 0.0;
  }
}

}    // namespace multiscale

/* ----------------------------------------------------------------------
   plugin registration: the layout of LAMMPS's documented lammpsplugin_t
   (Developer_plugins): version, style, name, info, author, creator, handle
------------------------------------------------------------------------- */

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

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  msgran_plugin_t plugin;
  plugin.version = MSGRAN_LAMMPS_VERSION;
  plugin.style = "pair";
  plugin.name = "msgran";
  plugin.info = "msgran: JKR + viscoelastic damping, eta per contact from a closing-speed table (multiscale)";
  plugin.author = "the multiscale project";
  plugin.creator.v1 = &create_msgran;
  plugin.handle = handle;
  reinterpret_cast<msgran_register_t>(regfunc)(&plugin, lmp);
}
