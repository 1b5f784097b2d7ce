/* granmix: the rotating drum wall, see fix_granmix_drum.h */

#include "fix_granmix_drum.h"

#include "atom.h"
#include "error.h"
#include "memory.h"
#include "update.h"
#include "utils.h"

#include "granmix_hertz_mindlin.h"

#include <cmath>
#include <cstring>
#include <mpi.h>

using namespace LAMMPS_NS;
using namespace FixConst;

FixGranmixDrum::FixGranmixDrum(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg), shear(nullptr)
{
  if (narg != 8 && narg != 11)
    error->all(FLERR, "Illegal fix granmix/drum command: R E restitution poisson friction [rotate omega t0]");
  radius_drum = utils::numeric(FLERR, arg[3], false, lmp);
  const double E = utils::numeric(FLERR, arg[4], false, lmp);
  const double e = utils::numeric(FLERR, arg[5], false, lmp);
  const double nu = utils::numeric(FLERR, arg[6], false, lmp);
  friction = utils::numeric(FLERR, arg[7], false, lmp);
  omega = t0 = 0.0;
  if (narg == 11) {
    if (strcmp(arg[8], "rotate") != 0) error->all(FLERR, "fix granmix/drum: unknown keyword {}", arg[8]);
    omega = utils::numeric(FLERR, arg[9], false, lmp);
    t0 = utils::numeric(FLERR, arg[10], false, lmp);
  }
  if (radius_drum <= 0.0) error->all(FLERR, "fix granmix/drum: drum radius must be > 0");
  if (E <= 0.0) error->all(FLERR, "fix granmix/drum: Young's modulus must be > 0");
  if (e <= 0.0 || e > 1.0) error->all(FLERR, "fix granmix/drum: restitution must be in (0, 1]");
  if (nu < 0.0 || nu >= 0.5) error->all(FLERR, "fix granmix/drum: poisson must be in [0, 0.5)");
  if (friction < 0.0) error->all(FLERR, "fix granmix/drum: friction must be >= 0");
  kn = granmix::normal_stiffness(E, nu);
  kt = granmix::tangential_stiffness(E, nu);
  damp = granmix::restitution_damping(e);

  scalar_flag = 1;           // atoms touching the wall
  extscalar = 0;
  restart_peratom = 1;
  create_attribute = 1;
  n_touching = 0.0;
  FixGranmixDrum::grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
  for (int i = 0; i < atom->nlocal; i++) shear[i][0] = shear[i][1] = shear[i][2] = 0.0;
}

FixGranmixDrum::~FixGranmixDrum()
{
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
  memory->destroy(shear);
}

int FixGranmixDrum::setmask() { return POST_FORCE; }

void FixGranmixDrum::init()
{
  if (!atom->radius_flag || !atom->rmass_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "fix granmix/drum requires atom style sphere");
}

void FixGranmixDrum::setup(int vflag) { post_force(vflag); }

void FixGranmixDrum::post_force(int /*vflag*/)
{
  double **x = atom->x, **v = atom->v, **f = atom->f, **w = atom->omega, **torque = atom->torque;
  double *radius = atom->radius, *rmass = atom->rmass;
  int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const double dt = update->dt;
  const bool history_update = update->setupflag == 0;
  // the wall turns from t0 on; at rest in the setup of the step at t0 (as a region turned by
  // a variable angle is)
  const double time = update->atime + (update->ntimestep - update->atimestep) * dt;
  const double wall_omega = (history_update && time > t0 + 0.5 * dt) ? omega : 0.0;
  const double R = radius_drum, rwall = -2.0 * radius_drum;
  int touching = 0;

  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double ri = radius[i];
    const double rxy2 = x[i][0] * x[i][0] + x[i][1] * x[i][1];
    const double inner = R - ri;                     // centres beyond this radius touch
    if (inner > 0.0 && rxy2 < inner * inner) {
      shear[i][0] = shear[i][1] = shear[i][2] = 0.0;
      continue;
    }
    const double rxy = std::sqrt(rxy2);
    if (rxy >= R || rxy == 0.0) continue;            // outside the drum: not this wall's atom
    touching++;
    const double gap = R - rxy;                      // centre to wall
    const double delta = ri - gap;
    const double nx = -x[i][0] / rxy, ny = -x[i][1] / rxy, nz = 0.0;    // wall -> centre
    // the wall's velocity at the contact point R (x, y) / rxy: omega z x r
    const double vwx = -wall_omega * R * x[i][1] / rxy, vwy = wall_omega * R * x[i][0] / rxy;
    const double reff = ri * rwall / (ri + rwall);
    double fc[3], tc[3];
    granmix::hertz_mindlin(nx, ny, nz, delta, reff, rmass[i], v[i][0] - vwx, v[i][1] - vwy, v[i][2],
                           ri * w[i][0], ri * w[i][1], ri * w[i][2], kn, kt, damp, friction, dt,
                           history_update, shear[i], fc, tc);
    const double li = ri;      // lever arm: the radius, as LAMMPS' wall contacts take it
    f[i][0] += fc[0];
    f[i][1] += fc[1];
    f[i][2] += fc[2];
    torque[i][0] -= li * tc[0];
    torque[i][1] -= li * tc[1];
    torque[i][2] -= li * tc[2];
  }
  n_touching = touching;
}

double FixGranmixDrum::compute_scalar()
{
  double all = 0.0;
  MPI_Allreduce(&n_touching, &all, 1, MPI_DOUBLE, MPI_SUM, world);
  return all;
}

double FixGranmixDrum::memory_usage() { return (double) atom->nmax * 3 * sizeof(double); }

void FixGranmixDrum::grow_arrays(int nmax) { memory->grow(shear, nmax, 3, "granmix/drum:shear"); }

void FixGranmixDrum::copy_arrays(int i, int j, int /*delflag*/)
{
  for (int m = 0; m < 3; m++) shear[j][m] = shear[i][m];
}

void FixGranmixDrum::set_arrays(int i) { shear[i][0] = shear[i][1] = shear[i][2] = 0.0; }

int FixGranmixDrum::pack_exchange(int i, double *buf)
{
  for (int m = 0; m < 3; m++) buf[m] = shear[i][m];
  return 3;
}

int FixGranmixDrum::unpack_exchange(int nlocal, double *buf)
{
  for (int m = 0; m < 3; m++) shear[nlocal][m] = buf[m];
  return 3;
}

int FixGranmixDrum::pack_restart(int i, double *buf)
{
  buf[0] = 4;                // this fix's count, its own slot included (other fixes skip by it)
  for (int m = 0; m < 3; m++) buf[m + 1] = shear[i][m];
  return 4;
}

void FixGranmixDrum::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int k = 0; k < nth; k++) m += static_cast<int>(extra[nlocal][m]);
  m++;
  for (int k = 0; k < 3; k++) shear[nlocal][k] = extra[nlocal][m++];
}

int FixGranmixDrum::size_restart(int /*nlocal*/) { return 4; }

int FixGranmixDrum::maxsize_restart() { return 4; }
