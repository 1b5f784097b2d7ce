/* granmix: what granmix/bridge and granmix/contact share: the closed forms of the pendular
   bridge law (Willett's force, Lian's rupture distance) and the per-type radii of the cutoffs. */

#ifndef LMP_GRANMIX_BRIDGE_LAW_H
#define LMP_GRANMIX_BRIDGE_LAW_H

#include <cmath>
#include <mpi.h>

#include "atom.h"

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

// largest radius of each type over all ranks (maxrad has ntypes + 1 entries): it sets the
// cutoffs of both granmix styles, as the granular styles do
inline void max_radius_per_type(const Atom *atom, MPI_Comm world, double *maxrad)
{
  const int n = atom->ntypes + 1;
  double *local = new double[n];
  for (int t = 0; t < n; t++) local[t] = 0.0;
  for (int i = 0; i < atom->nlocal; i++)
    local[atom->type[i]] = local[atom->type[i]] > atom->radius[i] ? local[atom->type[i]] : atom->radius[i];
  MPI_Allreduce(local, maxrad, n, MPI_DOUBLE, MPI_MAX, world);
  delete[] local;
}

}    // namespace granmix
}    // namespace LAMMPS_NS

#endif
