/* ----------------------------------------------------------------------
   multiscale: pair style msgran, a LAMMPS plugin (loaded with "plugin load").

   JKR adhesive elastic normal contact with viscoelastic damping between
   finite-size spheres (atom_style sphere), where each contact's damping
   coefficient eta is read, once, from a table by the contact's own normal
   closing speed at first touch and kept for the contact's lifetime.

   Written for the multiscale project; not derived from LAMMPS source code.
   Units: whatever the LAMMPS unit style is (the project uses "units lj").
------------------------------------------------------------------------- */

#ifndef MULTISCALE_MS_GRANULAR_H
#define MULTISCALE_MS_GRANULAR_H

#include "pair.h"

#include <string>
#include <vector>

namespace multiscale {

class PairMSGranular : public LAMMPS_NS::Pair {
 public:
  explicit PairMSGranular(LAMMPS_NS::LAMMPS *lmp);
  ~PairMSGranular() override;

  void compute(int eflag, int vflag) override;
  void settings(int narg, char **arg) override;
  void coeff(int narg, char **arg) override;
  void init_style() override;
  double init_one(int i, int j) override;

  // Damping coefficient the table gives at closing speed u >= 0 (public for clarity, not used by LAMMPS).
  double eta_at(double u) const;

 private:
  // --- law (pair_coeff) ---------------------------------------------------
  double youngs = 0.0;       // Young's modulus E (pressure units)
  double poisson = 0.0;      // Poisson ratio nu (dimensionless)
  double gamma = 0.0;        // surface energy per surface (energy / area); work of adhesion w = 2 gamma
  double emix = 0.0;         // effective modulus of two identical spheres, E* = E / (2 (1 - nu^2))
  std::vector<double> speeds;      // table closing speeds v_i, strictly increasing, > 0
  std::vector<double> log_speeds;  // ln v_i
  std::vector<double> etas;        // table damping coefficients eta_i >= 0 (LAMMPS viscoelastic units)
  bool have_coeff = false;

  // --- contact history ------------------------------------------------------
  int nslot = 16;          // K: contacts one atom may hold at once
  int history_index = -1;  // index into atom->darray of the per-atom slots
  double maxrad = 0.0;     // largest radius of any atom at init, sets the cutoff
  std::vector<double> fresh;  // scratch: the slots of one atom rebuilt during compute()

  void allocate();
  double pulloff_distance(double reff) const;
  double contact_radius(double reff, double dR) const;
};

}    // namespace multiscale

#endif
