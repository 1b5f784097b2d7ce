/* granmix: the closed forms of the pendular bridge law shared by granmix/bridge and
   granmix/contact (Willett's force, Lian's rupture distance). */

#ifndef LMP_GRANMIX_BRIDGE_LAW_H
#define LMP_GRANMIX_BRIDGE_LAW_H

#include <cmath>

namespace LAMMPS_NS {
namespace granmix {

constexpr double PI = 3.14159265358979323846;

// integral of 1/(1 + 2.1 k S + 10 k^2 S^2) dS from S to s_rup (closed form)
inline double willett_work_factor(double k, double S, double s_rup)
{
  const double a = 10.0 * k * k, b = 2.1 * k;
  const double q = std::sqrt(4.0 * a - b * b);
  return 2.0 / q * (std::atan((2.0 * a * s_rup + b) / q) - std::atan((2.0 * a * S + b) / q));
}

// Lian: s_rup = (1 + theta/2) V^(1/3) with V = vfrac 4 pi / 3 rmax^3, i.e. this times rmax
inline double rupture_coefficient(double cos_theta, double vfrac)
{
  return (1.0 + 0.5 * std::acos(cos_theta)) * std::cbrt(vfrac * 4.0 / 3.0 * PI);
}

}    // namespace granmix
}    // namespace LAMMPS_NS

#endif
