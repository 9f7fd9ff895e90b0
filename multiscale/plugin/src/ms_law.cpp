/* ----------------------------------------------------------------------
   multiscale: the contact law of pair style msgran and fix msgran/wall.

   Grammar (the words of LAMMPS's "pair_style granular" for this subset):

     <normal> <damping> <tangential> [rolling sds k g mu] [twisting sds k g mu]
              [detach lammps|fixed_grip]
     normal:     hertz/material E eta_n0 nu  |  jkr E eta_n0 nu gamma
     damping:    damping viscoelastic  |  damping viscoelastic/table N v_1 eta_1 ... v_N eta_N
     tangential: tangential linear_nohistory x_gamma_t mu_s  |  tangential mindlin NULL|k_t x_gamma_t mu_s

   Equations (one contact i-j, n = (x_i - x_j)/r, delta = R_i + R_j - r,
   R* = R_i R_j/(R_i + R_j), m* = m_i m_j/(m_i + m_j); a wall is a sphere
   of infinite radius and mass: R* = R_i, m* = m_i):

   Elastic moduli: 1/E* = (1 - nu^2)/E + (1 - nu^2)/E (pair), E* = E/(2(1 - nu^2))
   (wall), and the Mindlin stiffness k_t = 8 G* with
   1/G* = 2(2 - nu)(1 + nu)/E + 2(2 - nu)(1 + nu)/E (pair), G* = E/(4(2 - nu)(1 + nu))
   (wall) when k_t is NULL.

   Normal (Hertz 1882; Johnson, Kendall & Roberts, Proc. R. Soc. A 324
   (1971) 301; Johnson, Contact Mechanics, 1985, ch. 4 and sec. 5.5):
     hertz/material: a = sqrt(delta R*), F_ne = 4/3 E* a delta
     jkr: delta(a) = a^2/R* - 2 sqrt(pi gamma a / E*)  (work of adhesion w = 2 gamma),
          F_ne = 4 E* a^3/(3 R*) - 2 pi a^2 sqrt(4 gamma E* / (pi a)),
          F_pulloff = 3 pi gamma R*; a from the closed form of the quartic
          (Cardano/Ferrari), the largest real root, real on the whole
          stable branch down to delta = -3^(2/3) delta_c.
   Damping (viscoelastic; Tsuji et al. 1992 style, LAMMPS's convention):
     prefactor eta_d = eta m* a, F_nd = -eta_d v_n, v_n = (v_i - v_j).n
     (projected on the CURRENT normal, as LAMMPS 22 Jul 2025 does).
     eta = eta_n0, or, with a table, eta = table(|v_n|) at the contact's
     first step (linear in ln v between the entries, held at the ends),
     kept for the contact's lifetime.
   Critical normal force: F_ncrit = |F_ne + 2 F_pulloff| (jkr: Thornton &
   Yin 1991; Marshall 2009), |F_ne + F_nd| (hertz).
   Tangential (relative velocity at the contact point
   v_tr = v_t - (R_i w_i + R_j w_j) x n, v_t = v_r - v_n n):
     linear_nohistory: F_t = -min(mu_s F_ncrit, x_t eta_d |v_tr|) v_tr/|v_tr|
     mindlin (Mindlin 1949; Luding, Gran. Matter 10 (2008) 235, eq. 17-18):
          history xi rotated onto the tangent plane (magnitude kept) when
          |xi.n| k_t a > 1e-10 F_scrit, then xi += v_tr dt;
          F_t = -k_t a xi - x_t eta_d v_tr; if |F_t| > F_scrit = mu_s F_ncrit,
          F_t is scaled to F_scrit and xi = -(F_t + x_t eta_d v_tr)/(k_t a).
   Torque on i from F_t: -(R_i - delta/2) n x F_t (wall: -R_i n x F_t).
   Rolling (sds; Luding 2008; rolling velocity of Wang et al., Particuology
   23 (2015) 49, eq. 31): v_rl = R* (w_i - w_j) x n, history xi_r rotated like
   xi, xi_r += v_rl dt, F_r = -k_roll xi_r - gamma_roll v_rl, capped at
   mu_roll F_ncrit (xi_r reset to the capped spring), torque R* n x F_r.
   Twisting (sds; Marshall, J. Comput. Phys. 228 (2009) 1541, eq. 29-34, 44):
   w_t = (w_i - w_j).n, theta += w_t dt, M_t = -k_twist theta - gamma_twist w_t,
   capped at mu_twist F_ncrit, torque M_t n.
   History is advanced only outside LAMMPS's setup force evaluation.

   Written for the multiscale project from the published equations and the
   documented behaviour of LAMMPS's granular models (their order of
   evaluation is followed so that results agree to round-off); no LAMMPS
   source code is copied.
------------------------------------------------------------------------- */

#include "ms_law.h"

#include "error.h"
#include "lammps.h"
#include "utils.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <string>

using namespace LAMMPS_NS;

namespace {

constexpr double PI = 3.14159265358979323846;
constexpr double TWO_PI = 6.28318530717958647692;
constexpr double FOUR_THIRDS = 1.33333333333333333333;
constexpr double PI27SQ = 266.479318829412648029;          // 27 pi^2
constexpr double THREE_ROOT3 = 5.19615242270663202362;     // 3 sqrt(3)
constexpr double SIX_ROOT6 = 14.69693845669906728801;      // 6 sqrt(6)
constexpr double INV_ROOT6 = 0.40824829046386307274;       // 1/sqrt(6)
constexpr double JKR_PREFIX = 1.2277228507842888;          // cbrt(3 pi^2 / 16)
constexpr double FIXED_GRIP_FACTOR = 2.0800838230519041;   // 3^(2/3)
constexpr double FRAME_EPS = 1e-10;

// messages are composed here ("{}" replaced in turn): the wheel's header-only fmt cannot format
// floating-point values or temporaries
inline std::string piece(const std::string &x) { return x; }
inline std::string piece(const char *x) { return x; }
inline std::string piece(int x) { return std::to_string(x); }
inline std::string piece(long x) { return std::to_string(x); }
inline std::string piece(double x)
{
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char b[40];
  std::snprintf(b, sizeof(b), "%.17g", x);
  return b;
}
inline std::string say(const char *pattern) { return pattern; }
template <typename T, typename... Rest> std::string say(const char *pattern, const T &first, const Rest &...rest)
{
  const char *at = std::strstr(pattern, "{}");
  if (!at) return pattern;
  return std::string(pattern, at) + piece(first) + say(at + 2, rest...);
}

inline double dot(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline double norm(const double *a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }
inline void cross(const double *a, const double *b, double *c)
{
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

// project v onto the plane normal to the unit vector n, keeping |v| (0 if v is along n)
inline void onto_plane(double *v, const double *n)
{
  const double along = dot(v, n);
  const double before = norm(v);
  for (int k = 0; k < 3; k++) v[k] -= along * n[k];
  const double after = norm(v);
  const double s = (after > 0.0) ? before / after : 0.0;
  for (int k = 0; k < 3; k++) v[k] *= s;
}

struct Words {
  LAMMPS *lmp;
  char **arg;
  int i, last;
  const char *who;

  [[noreturn]] void fail(const std::string &msg) const
  {
    lmp->error->all(FLERR, say("{}: {}", who, msg));
    std::abort();    // not reached
  }
  bool more() const { return i < last; }
  const char *word(const char *what)
  {
    if (i >= last) fail(say("missing {} after '{}'", what, i > 0 ? arg[i - 1] : ""));
    return arg[i++];
  }
  // a finite number >= lo (> lo if open), <= hi
  double number(const char *name, double lo, bool open, double hi = INFINITY, bool hi_open = false)
  {
    const char *w = word(name);
    char *end = nullptr;
    errno = 0;
    const double x = std::strtod(w, &end);
    const std::string range = say("{}{}, {}{}", open ? "(" : "[", piece(lo).c_str(),
                                          std::isinf(hi) ? "inf" : piece(hi).c_str(), hi_open ? ")" : "]");
    if (end == w || *end != '\0' || !std::isfinite(x))
      fail(say("{} = '{}' is not a finite number (allowed: {})", name, w, range.c_str()));
    if ((open ? !(x > lo) : !(x >= lo)) || (hi_open ? !(x < hi) : !(x <= hi)))
      fail(say("{} = {} is out of range (allowed: {})", name, w, range.c_str()));
    return x;
  }
  int integer(const char *name, int lo, int hi)
  {
    const char *w = word(name);
    char *end = nullptr;
    const long x = std::strtol(w, &end, 10);
    if (end == w || *end != '\0' || x < lo || x > hi)
      fail(say("{} = '{}' must be an integer in [{}, {}]", name, w, lo, hi));
    return static_cast<int>(x);
  }
};

}    // namespace

namespace multiscale {

void ContactLaw::parse(LAMMPS *lmp, int first, int last, char **arg, bool wall, const char *who)
{
  Words w{lmp, arg, first, last, who};
  *this = ContactLaw();
  is_wall = wall;

  const std::string nm = w.word("normal model (hertz/material or jkr)");
  if (nm == "hertz/material") {
    normal = HERTZ_MATERIAL;
  } else if (nm == "jkr") {
    normal = JKR;
  } else {
    w.fail(say("unknown normal model '{}' (allowed: hertz/material E eta_n0 nu | jkr E eta_n0 nu gamma)",
                       nm.c_str()));
  }
  youngs = w.number("E (Young's modulus)", 0.0, true);
  eta_n0 = w.number("eta_n0 (viscoelastic damping)", 0.0, false);
  poisson = w.number("nu (Poisson ratio)", -1.0, true, 0.5, false);
  if (normal == JKR) cohesion = w.number("gamma (surface energy)", 0.0, true);

  bool have_damping = false, have_tangential = false, have_detach = false;
  while (w.more()) {
    const std::string key = w.word("keyword");
    if (key == "damping") {
      if (have_damping) w.fail("'damping' given twice");
      have_damping = true;
      const std::string model = w.word("damping model (viscoelastic or viscoelastic/table)");
      if (model == "viscoelastic") {
        table = false;
      } else if (model == "viscoelastic/table") {
        table = true;
        const int n = w.integer("N (table length)", 1, 10000);
        for (int k = 0; k < n; k++) {
          const std::string vname = say("v_{} (table speed)", k + 1);
          const std::string ename = say("eta_{} (table damping)", k + 1);
          const double v = w.number(vname.c_str(), 0.0, true);
          const double e = w.number(ename.c_str(), 0.0, false);
          if (k > 0 && !(v > speeds.back()))
            w.fail(say("table speeds must be strictly increasing (v_{} = {} after v_{} = {})", k + 1,
                               piece(v).c_str(), k, piece(speeds.back()).c_str()));
          speeds.push_back(v);
          log_speeds.push_back(std::log(v));
          etas.push_back(e);
        }
        if (eta_n0 != 0.0)
          w.fail(say("eta_n0 = {} must be 0 with damping viscoelastic/table (the table gives eta)",
                             piece(eta_n0).c_str()));
      } else {
        w.fail(say("unknown damping model '{}' (allowed: viscoelastic | viscoelastic/table N v_1 eta_1 "
                           "...)", model.c_str()));
      }
    } else if (key == "tangential") {
      if (have_tangential) w.fail("'tangential' given twice");
      have_tangential = true;
      const std::string model = w.word("tangential model (linear_nohistory or mindlin)");
      if (model == "linear_nohistory") {
        tangential = LINEAR_NOHISTORY;
      } else if (model == "mindlin") {
        tangential = MINDLIN;
        if (w.more() && std::strcmp(arg[w.i], "NULL") == 0) {
          w.i++;
          kt = -1.0;
        } else {
          kt = w.number("k_t (Mindlin tangential stiffness, or NULL)", 0.0, true);
        }
      } else {
        w.fail(say("unknown tangential model '{}' (allowed: linear_nohistory x_gamma_t mu_s | mindlin "
                           "NULL|k_t x_gamma_t mu_s)", model.c_str()));
      }
      xt = w.number("x_gamma_t (tangential damping ratio)", 0.0, false);
      mu_s = w.number("mu_s (sliding friction)", 0.0, false);
    } else if (key == "rolling" || key == "twisting") {
      const bool roll = key == "rolling";
      if (roll ? rolling : twisting) w.fail(say("'{}' given twice", key.c_str()));
      const std::string model = w.word("model (sds)");
      if (model != "sds") w.fail(say("unknown {} model '{}' (allowed: sds k gamma mu)", key.c_str(), model.c_str()));
      const double k = w.number(roll ? "k_roll" : "k_twist", 0.0, true);
      const double g = w.number(roll ? "gamma_roll" : "gamma_twist", 0.0, false);
      const double m = w.number(roll ? "mu_roll" : "mu_twist", 0.0, false);
      if (roll) {
        rolling = true;
        k_roll = k, gamma_roll = g, mu_roll = m;
      } else {
        twisting = true;
        k_twist = k, gamma_twist = g, mu_twist = m;
      }
    } else if (key == "detach") {
      if (have_detach) w.fail("'detach' given twice");
      have_detach = true;
      const std::string rule = w.word("detach rule (lammps or fixed_grip)");
      if (rule == "lammps") {
        detach = DETACH_LAMMPS;
      } else if (rule == "fixed_grip") {
        detach = FIXED_GRIP;
      } else {
        w.fail(say("unknown detach rule '{}' (allowed: lammps | fixed_grip)", rule.c_str()));
      }
    } else {
      w.fail(say("unknown keyword '{}' (allowed: damping, tangential, rolling, twisting, detach)", key.c_str()));
    }
  }
  if (!have_tangential)
    w.fail("a tangential model is required (tangential linear_nohistory x_gamma_t mu_s | tangential mindlin ...)");
  if (detach == FIXED_GRIP && normal != JKR) w.fail("detach fixed_grip needs the jkr normal model");

  // effective moduli, in LAMMPS's order of operations
  if (!wall) {
    const double f = (1 - poisson * poisson) / youngs;
    emix = 1 / (f + f);
  } else {
    emix = youngs / (2 * (1 - poisson * poisson));
  }
  kn = FOUR_THIRDS * emix;
  if (tangential == MINDLIN && kt == -1.0) {
    if (!wall) {
      const double f = 2 * (2 - poisson) * (1 + poisson) / youngs;
      kt = 8.0 * (1 / (f + f));
    } else {
      kt = 8.0 * (youngs / (4.0 * (2 - poisson) * (1 + poisson)));
    }
  }
  if (!table) {
    speeds.clear();
    etas.clear();
    log_speeds.clear();
  }
  have = true;
}

/* ---------------------------------------------------------------------- */

double ContactLaw::detach_distance(double reff) const
{
  if (normal != JKR || !(reff > 0.0)) return 0.0;
  // delta_c = (3 pi^2 gamma^2 R* / (16 E*^2))^(1/3): load-controlled pull-off (F = -3 pi gamma R*)
  const double dc = JKR_PREFIX * std::cbrt(reff * cohesion * cohesion / (emix * emix));
  // fixed grip: the stable branch ends where d delta/d a = 0, at delta = -3^(2/3) delta_c
  return (detach == FIXED_GRIP) ? FIXED_GRIP_FACTOR * dc : dc;
}

bool ContactLaw::touching(double rsq, double radsum, double reff, bool was) const
{
  if (normal == JKR && was) {
    const double reach = radsum + detach_distance(reff);
    return rsq < reach * reach;
  }
  return rsq < radsum * radsum;
}

double ContactLaw::eta_at(double u) const
{
  if (!table) return eta_n0;
  const int n = static_cast<int>(speeds.size());
  if (!(u > speeds[0])) return etas[0];
  if (u >= speeds[n - 1]) return etas[n - 1];
  int k = 0;
  while (u >= speeds[k + 1]) k++;    // speeds[k] <= u < speeds[k+1]
  const double t = (std::log(u) - log_speeds[k]) / (log_speeds[k + 1] - log_speeds[k]);
  return etas[k] + t * (etas[k + 1] - etas[k]);
}

/* ----------------------------------------------------------------------
   JKR: largest real root a of a^4 - 2 dR a^2 - c^2 a + dR^2 = 0
   (c = 2 R* sqrt(pi gamma/E*), from delta(a) = a^2/R* - c sqrt(a)/R*),
   closed form by the resolvent cubic; negative radicands from round-off
   are clamped to 0 (they are real down to delta = -3^(2/3) delta_c).
------------------------------------------------------------------------- */

double ContactLaw::jkr_contact_radius(double reff, double dR) const
{
  const double r2 = reff * reff;
  const double dr2 = dR * dR;
  const double t0 = cohesion * cohesion * r2 * r2 * emix;
  const double t1 = PI27SQ * t0;
  const double t2 = 8.0 * dR * dr2 * emix * emix * emix;
  const double t3 = 4.0 * dr2 * emix;
  const double s1 = std::fmax(0.0, t0 * (t1 + 2.0 * t2));
  const double t4 = std::cbrt(t1 + t2 + THREE_ROOT3 * PI * std::sqrt(s1));
  const double t5 = t3 / t4 + t4 / emix;
  const double s2 = std::fmax(0.0, 2.0 * dR + t5);
  const double t6 = std::sqrt(s2);
  const double s3 = std::fmax(0.0, 4.0 * dR - t5 + SIX_ROOT6 * cohesion * PI * r2 / (emix * t6));
  return INV_ROOT6 * (t6 + std::sqrt(s3));
}

/* ---------------------------------------------------------------------- */

void ContactLaw::compute(const ContactGeometry &g, double *hist, bool fresh, bool history_update, double dt,
                         double *force, double *torque, double *torque_j) const
{
  const double r = std::sqrt(g.rsq);
  const double rinv = 1.0 / r;
  const double delta = g.radsum - r;
  const double dR = delta * g.reff;
  double n[3], vr[3], vt[3], wr[3], tmp[3], vtr[3];
  for (int k = 0; k < 3; k++) n[k] = rinv * g.dx[k];
  for (int k = 0; k < 3; k++) vr[k] = g.vi[k] - g.vj[k];
  const double vnnr = dot(vr, n);
  for (int k = 0; k < 3; k++) vt[k] = vr[k] - vnnr * n[k];
  for (int k = 0; k < 3; k++) wr[k] = g.radi * g.wi[k] + g.radj * g.wj[k];
  cross(wr, n, tmp);
  for (int k = 0; k < 3; k++) vtr[k] = vt[k] - tmp[k];
  const double vrel = norm(vtr);

  // normal force and the critical force of the friction limits
  double a, fne;
  double fpull = 0.0;
  if (normal == JKR) {
    a = jkr_contact_radius(g.reff, dR);
    const double a2 = a * a;
    fne = kn * a * a2 / g.reff - TWO_PI * a2 * std::sqrt(4.0 * cohesion * emix / (PI * a));
    fpull = 3.0 * PI * cohesion * g.reff;
  } else {
    a = std::sqrt(dR);
    fne = kn * a * delta;
  }
  if (fresh) {
    hist[8] = std::fabs(vnnr);
    hist[0] = eta_at(hist[8]);
  }
  const double eta = hist[0];
  const double damp_pre = eta * g.meff * a;
  const double fdamp = -damp_pre * vnnr;
  const double fntot = fne + fdamp;
  const double fncrit = (normal == JKR) ? std::fabs(fne + 2.0 * fpull) : std::fabs(fntot);

  // tangential force
  double fs[3];
  const double tdamp = xt * damp_pre;
  const double fscrit = mu_s * fncrit;
  if (tangential == LINEAR_NOHISTORY) {
    const double fsmag = tdamp * vrel;
    const double ft = (vrel != 0.0) ? ((fscrit < fsmag) ? fscrit : fsmag) / vrel : 0.0;
    for (int k = 0; k < 3; k++) fs[k] = -ft * vtr[k];
  } else {
    double *xi = hist + 1;
    const double ka = kt * a;
    if (history_update) {
      if ((std::fabs(dot(xi, n)) * ka) > (FRAME_EPS * fscrit)) onto_plane(xi, n);
      for (int k = 0; k < 3; k++) tmp[k] = dt * vtr[k];
      for (int k = 0; k < 3; k++) xi[k] = xi[k] + tmp[k];
    }
    double fd[3];
    for (int k = 0; k < 3; k++) fs[k] = -ka * xi[k];
    for (int k = 0; k < 3; k++) fd[k] = -tdamp * vtr[k];
    for (int k = 0; k < 3; k++) fs[k] = fs[k] + fd[k];
    const double magfs = norm(fs);
    if (magfs > fscrit) {
      if (norm(xi) != 0.0) {
        const double s = fscrit * (1.0 / magfs);
        for (int k = 0; k < 3; k++) xi[k] = s * fs[k];
        for (int k = 0; k < 3; k++) xi[k] = xi[k] + tdamp * vtr[k];
        const double inv = -1.0 / ka;
        for (int k = 0; k < 3; k++) xi[k] *= inv;
        for (int k = 0; k < 3; k++) fs[k] *= s;
      } else {
        fs[0] = fs[1] = fs[2] = 0.0;
      }
    }
  }

  for (int k = 0; k < 3; k++) force[k] = fntot * n[k];
  for (int k = 0; k < 3; k++) force[k] = force[k] + fs[k];
  cross(n, fs, torque);
  const double lever = is_wall ? g.radi : g.radi - 0.5 * delta;
  // j's own evaluation sees -n and -F_t: the same n x F_t, its own lever, and the rolling/twisting torques negated
  if (torque_j) {
    const double lever_j = g.radj - 0.5 * delta;
    for (int k = 0; k < 3; k++) torque_j[k] = (-1 * torque[k]) * lever_j;
  }
  for (int k = 0; k < 3; k++) torque[k] = (-1 * torque[k]) * lever;

  double relrot[3];
  if (rolling || twisting)
    for (int k = 0; k < 3; k++) relrot[k] = g.wi[k] - g.wj[k];

  if (rolling) {
    double vrl[3], xr[3], fr[3];
    vrl[0] = g.reff * (relrot[1] * n[2] - relrot[2] * n[1]);
    vrl[1] = g.reff * (relrot[2] * n[0] - relrot[0] * n[2]);
    vrl[2] = g.reff * (relrot[0] * n[1] - relrot[1] * n[0]);
    const double frcrit = mu_roll * fncrit;
    for (int k = 0; k < 3; k++) xr[k] = hist[4 + k];
    if (history_update) {
      if ((std::fabs(dot(xr, n)) * k_roll) > (FRAME_EPS * frcrit)) onto_plane(xr, n);
      for (int k = 0; k < 3; k++) tmp[k] = dt * vrl[k];
      for (int k = 0; k < 3; k++) xr[k] = xr[k] + tmp[k];
    }
    for (int k = 0; k < 3; k++) fr[k] = -k_roll * xr[k] + -gamma_roll * vrl[k];
    const double magfr = norm(fr);
    if (magfr > frcrit) {
      if (norm(xr) != 0.0) {
        const double kinv = 1.0 / k_roll;
        const double minv = 1.0 / magfr;
        const double s = -frcrit * kinv * minv;
        const double sg = -gamma_roll * kinv;
        for (int k = 0; k < 3; k++) xr[k] = s * fr[k] + sg * vrl[k];
        const double c = frcrit * minv;
        for (int k = 0; k < 3; k++) fr[k] *= c;
      } else {
        fr[0] = fr[1] = fr[2] = 0.0;
      }
    }
    if (history_update)
      for (int k = 0; k < 3; k++) hist[4 + k] = xr[k];
    double tr[3];
    cross(n, fr, tr);
    for (int k = 0; k < 3; k++) tr[k] *= g.reff;
    for (int k = 0; k < 3; k++) torque[k] = torque[k] + tr[k];
    if (torque_j)
      for (int k = 0; k < 3; k++) torque_j[k] = torque_j[k] - tr[k];
  }

  if (twisting) {
    const double magtwist = dot(relrot, n);
    if (history_update) hist[7] += magtwist * dt;
    double mt = -k_twist * hist[7] - gamma_twist * magtwist;
    const double sign = static_cast<double>((magtwist > 0.0) - (magtwist < 0.0));
    const double mtcrit = mu_twist * fncrit;
    if (std::fabs(mt) > mtcrit) {
      hist[7] = (mtcrit * sign - gamma_twist * magtwist) / k_twist;
      mt = -mtcrit * sign;
    }
    for (int k = 0; k < 3; k++) torque[k] = torque[k] + mt * n[k];
    if (torque_j)
      for (int k = 0; k < 3; k++) torque_j[k] = torque_j[k] - mt * n[k];
  }
}

}    // namespace multiscale
