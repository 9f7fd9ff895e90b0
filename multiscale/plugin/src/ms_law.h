/* ----------------------------------------------------------------------
   multiscale: the contact law shared by pair style msgran and fix
   msgran/wall (see ms_law.cpp for the equations and their sources).

   Written for the multiscale project; no LAMMPS source code is copied.
   Units: whatever the LAMMPS unit style is (the project uses "units lj").
------------------------------------------------------------------------- */

#ifndef MULTISCALE_MS_LAW_H
#define MULTISCALE_MS_LAW_H

#include <string>
#include <vector>

namespace LAMMPS_NS {
class LAMMPS;
class Error;
}    // namespace LAMMPS_NS

namespace multiscale {

// values kept per contact, after the slot's key (partner ID for pairs, touch flag for the wall):
//   [0] eta, [1..3] tangential displacement, [4..6] rolling displacement, [7] twisting angle,
//   [8] normal closing speed |v_n| at first touch (what eta was chosen by; read by the project's analyses)
constexpr int LAW_HISTORY = 9;
constexpr int SLOT_VALUES = 1 + LAW_HISTORY;

struct ContactGeometry {
  const double *dx;        // x_i - x_j (pair) or x_i - wall point (wall)
  double rsq;              // |dx|^2
  double radi, radj;       // radii (radj = 0 for a flat wall)
  double radsum, reff;     // R_i + R_j (wall: R_i), R* = R_i R_j / (R_i + R_j) (wall: R_i)
  double meff;             // m* = m_i m_j / (m_i + m_j) (wall: m_i)
  const double *vi, *vj;   // velocities
  const double *wi, *wj;   // angular velocities
};

class ContactLaw {
 public:
  enum Normal { HERTZ_MATERIAL, JKR };
  enum Tangential { LINEAR_NOHISTORY, MINDLIN };
  enum Detach { DETACH_LAMMPS, FIXED_GRIP };

  // parse the words arg[first..last) (granular grammar, see ms_law.cpp); wall: walls mix E, G as LAMMPS does
  void parse(LAMMPS_NS::LAMMPS *lmp, int first, int last, char **arg, bool wall, const char *who);
  bool defined() const { return have; }

  // pull-off overlap magnitude (> 0) at which an existing contact breaks (0 for a non-adhesive law)
  double detach_distance(double reff) const;
  // is the pair in contact now, given whether it was at the last step
  bool touching(double rsq, double radsum, double reff, bool was) const;
  // force on i (3) and torque on i (3); hist = LAW_HISTORY values of this contact (updated);
  // fresh: first step of the contact (eta is chosen from the table then)
  // torque_j (optional, pairs only): the torque on j, bit for bit what j's own evaluation of the contact gives
  void compute(const ContactGeometry &g, double *hist, bool fresh, bool history_update, double dt,
               double *force, double *torque, double *torque_j = nullptr) const;
  double eta_at(double u) const;

  // JKR contact radius on the stable branch at dR = delta R*
  double jkr_contact_radius(double reff, double dR) const;

  bool is_wall = false;

 private:
  bool have = false;
  Normal normal = JKR;
  double youngs = 0.0, eta_n0 = 0.0, poisson = 0.0, cohesion = 0.0;
  double emix = 0.0, kn = 0.0;    // E*, 4/3 E*
  bool table = false;
  std::vector<double> speeds, log_speeds, etas;
  Tangential tangential = LINEAR_NOHISTORY;
  double kt = 0.0, xt = 0.0, mu_s = 0.0;
  bool rolling = false, twisting = false;
  double k_roll = 0.0, gamma_roll = 0.0, mu_roll = 0.0;
  double k_twist = 0.0, gamma_twist = 0.0, mu_twist = 0.0;
  Detach detach = DETACH_LAMMPS;
};

}    // namespace multiscale

#endif
