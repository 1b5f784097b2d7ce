/* granmix: the Hertz-Mindlin contact law of granmix/contact and granmix/drum, in one place.

   The law pair granular computes for `hertz/material E e nu tangential mindlin NULL 1.0 mu
   damping coeff_restitution`: Hertz normal force k_n a delta (a = sqrt(R* delta)), damping
   eta_n = d sqrt(m* k_n a) with d from the restitution coefficient, Mindlin tangential spring
   k_t a on the stored tangential displacement (kept in the current tangent plane with its
   length), damping eta_t = eta_n, Coulomb limit mu |F_n|. */

#ifndef LMP_GRANMIX_HERTZ_MINDLIN_H
#define LMP_GRANMIX_HERTZ_MINDLIN_H

#include <cmath>

namespace LAMMPS_NS {
namespace granmix {

// damping prefactor of the restitution coefficient e for a Hertz contact: eta_n = d sqrt(m* k_n a)
inline double restitution_damping(double e)
{
  constexpr double pi = 3.14159265358979323846;
  if (e >= 1.0) return 0.0;
  const double l = std::log(e);
  return -std::sqrt(5.0) * l / std::sqrt(pi * pi + l * l);
}

// 4/3 E* and 8 G* of two bodies of one material (E, nu)
inline double normal_stiffness(double E, double nu) { return 4.0 / 3.0 * E / (2.0 * (1.0 - nu * nu)); }
inline double tangential_stiffness(double E, double nu) { return 8.0 * E / (4.0 * (2.0 - nu) * (1.0 + nu)); }

/* One step of a touching contact. n: unit normal from j to i; vr = v_i - v_j; w = r_i w_i + r_j w_j
   (j's rotation as seen at the contact); s: the stored tangential displacement of i relative
   to j, updated in place when history_update. Returns the force on i in f and n x F_t in t. */
inline void hertz_mindlin(double nx, double ny, double nz, double delta, double reff, double meff, double vrx,
                          double vry, double vrz, double wx, double wy, double wz, double kn, double kt,
                          double damp, double friction, double dt, bool history_update, double *s, double *f,
                          double *t)
{
  const double a = std::sqrt(delta * reff);
  const double vn = vrx * nx + vry * ny + vrz * nz;
  // tangential velocity of the contact point: v_t - (r_i w_i + r_j w_j) x n
  const double vtx = vrx - vn * nx - (wy * nz - wz * ny);
  const double vty = vry - vn * ny - (wz * nx - wx * nz);
  const double vtz = vrz - vn * nz - (wx * ny - wy * nx);
  const double kna = kn * a;
  const double etan = damp * std::sqrt(meff * kna);
  const double fn = kna * delta - etan * vn;             // elastic + damping, not clipped
  const double kta = kt * a;
  const double fscrit = friction * std::fabs(fn);
  double sx = s[0], sy = s[1], sz = s[2];
  if (history_update) {
    // keep the stored displacement in the current tangent plane, with its length
    const double sn = sx * nx + sy * ny + sz * nz;
    if (std::fabs(sn) * kta > 1.0e-10 * fscrit) {
      const double old2 = sx * sx + sy * sy + sz * sz;
      sx -= sn * nx;
      sy -= sn * ny;
      sz -= sn * nz;
      const double new2 = sx * sx + sy * sy + sz * sz;
      const double scale = new2 > 0.0 ? std::sqrt(old2 / new2) : 0.0;
      sx *= scale;
      sy *= scale;
      sz *= scale;
    }
    sx += vtx * dt;
    sy += vty * dt;
    sz += vtz * dt;
  }
  double ftx = -kta * sx - etan * vtx, fty = -kta * sy - etan * vty, ftz = -kta * sz - etan * vtz;
  const double ft2 = ftx * ftx + fty * fty + ftz * ftz;
  if (ft2 > fscrit * fscrit) {          // sliding: Coulomb limit, spring kept elastic
    if (sx != 0.0 || sy != 0.0 || sz != 0.0) {
      const double scale = fscrit / std::sqrt(ft2);
      ftx *= scale;
      fty *= scale;
      ftz *= scale;
      sx = -(ftx + etan * vtx) / kta;
      sy = -(fty + etan * vty) / kta;
      sz = -(ftz + etan * vtz) / kta;
    } else {
      ftx = fty = ftz = 0.0;
    }
  }
  s[0] = sx;
  s[1] = sy;
  s[2] = sz;
  f[0] = fn * nx + ftx;
  f[1] = fn * ny + fty;
  f[2] = fn * nz + ftz;
  t[0] = ny * ftz - nz * fty;
  t[1] = nz * ftx - nx * ftz;
  t[2] = nx * fty - ny * ftx;
}

}    // namespace granmix
}    // namespace LAMMPS_NS

#endif
