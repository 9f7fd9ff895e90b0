/* ----------------------------------------------------------------------
   multiscale: pair style msgran, a LAMMPS plugin (loaded with "plugin load").

   The granular contact law of ms_law.h (JKR or Hertz normal force,
   viscoelastic damping with a per-contact eta, linear_nohistory or Mindlin
   tangential force, SDS rolling and twisting) between finite-size spheres
   (atom_style sphere), with the words of LAMMPS's "pair_style granular".

   Written for the multiscale project; not derived from LAMMPS source code.
   Units: whatever the LAMMPS unit style is (the project uses "units lj").
------------------------------------------------------------------------- */

#ifndef MULTISCALE_MS_GRANULAR_H
#define MULTISCALE_MS_GRANULAR_H

#include "ms_law.h"
#include "pair.h"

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

 private:
  ContactLaw law;

  // --- contact history ------------------------------------------------------
  int nslot = 16;          // K: contacts one atom may hold at once
  int history_index = -1;  // index into atom->darray of the per-atom slots
  double maxrad = 0.0;     // largest radius of any atom at init, sets the cutoff
  double max_reach = 0.0;  // longest detach distance of any pair (that of the two largest spheres)
  std::vector<double> fresh;  // scratch: the slots of the owned atoms rebuilt during compute()
  std::vector<int> count;     // scratch: contacts found so far per owned atom

  void allocate();
};

}    // namespace multiscale

#endif
