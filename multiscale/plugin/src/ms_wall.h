/* ----------------------------------------------------------------------
   multiscale: fix msgran/wall, the flat-wall counterpart of pair style
   msgran (same contact law, ms_law.h), a LAMMPS plugin.

     fix ID group msgran/wall granular <law words of pair_coeff> zplane zlo NULL

   Written for the multiscale project; not derived from LAMMPS source code.
------------------------------------------------------------------------- */

#ifndef MULTISCALE_MS_WALL_H
#define MULTISCALE_MS_WALL_H

#include "fix.h"
#include "ms_law.h"

#include <string>

namespace multiscale {

class FixMSGranWall : public LAMMPS_NS::Fix {
 public:
  FixMSGranWall(LAMMPS_NS::LAMMPS *lmp, int narg, char **arg);

  void post_constructor() override;
  int setmask() override;
  void init() override;
  void setup(int vflag) override;
  void post_force(int vflag) override;

 private:
  ContactLaw law;
  double zlo = 0.0;
  std::string history_fix, history_name;
  int history_index = -1;
};

}    // namespace multiscale

#endif
