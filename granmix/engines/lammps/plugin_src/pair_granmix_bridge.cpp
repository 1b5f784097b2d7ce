/* granmix: hysteretic pendular liquid bridge, see pair_granmix_bridge.h */

#include "pair_granmix_bridge.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "update.h"
#include "utils.h"

#include "granmix_bridge_law.h"
#include "granmix_restart.h"

#include <cmath>
#include <cstring>
#include <mpi.h>

using namespace LAMMPS_NS;

static constexpr double MY_PI = 3.14159265358979323846;

using granmix::rupture_coefficient;
using granmix::willett_work_factor;

PairGranmixBridge::PairGranmixBridge(LAMMPS *lmp) : Pair(lmp)
{
  single_enable = 0;
  restartinfo = 1;
  no_virial_fdotr_compute = 1;
  finitecutflag = 1;
  costh = vfrac = srup_coef = f0_coef = v_coef = k_coef = nullptr;
  maxrad = nullptr;
  gamma = mu = smin = rvol = 0.0;
  max_partners = 0;
  bridge_index = -1;
  size_list = 0;
  n_formed = n_broken = e_ruptured = 0.0;
  nextra = 4;
  pvector = new double[nextra];
  for (int k = 0; k < nextra; k++) pvector[k] = 0.0;
}

PairGranmixBridge::~PairGranmixBridge()
{
  delete[] pvector;
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
    memory->destroy(costh);
    memory->destroy(vfrac);
    memory->destroy(srup_coef);
    memory->destroy(f0_coef);
    memory->destroy(v_coef);
    memory->destroy(k_coef);
  }
  delete[] maxrad;
}

void PairGranmixBridge::allocate()
{
  allocated = 1;
  const int n = atom->ntypes + 1;
  memory->create(setflag, n, n, "pair:setflag");
  memory->create(cutsq, n, n, "pair:cutsq");
  memory->create(costh, n, n, "pair:costh");
  memory->create(vfrac, n, n, "pair:vfrac");
  memory->create(srup_coef, n, n, "pair:srup_coef");
  memory->create(f0_coef, n, n, "pair:f0_coef");
  memory->create(v_coef, n, n, "pair:v_coef");
  memory->create(k_coef, n, n, "pair:k_coef");
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) setflag[i][j] = 0;
  maxrad = new double[n];
}

void PairGranmixBridge::settings(int narg, char **arg)
{
  if (narg < 2) error->all(FLERR, "Illegal pair_style granmix/bridge command: "
                                 "gamma max_partners [viscosity mu s_min] [volume_radius R]");
  gamma = std::stod(arg[0]);
  max_partners = std::stoi(arg[1]);
  if (gamma <= 0.0) error->all(FLERR, "pair granmix/bridge: gamma must be > 0");
  if (max_partners < 1) error->all(FLERR, "pair granmix/bridge: max_partners must be >= 1");
  mu = smin = rvol = 0.0;
  for (int k = 2; k < narg;) {
    if (strcmp(arg[k], "viscosity") == 0 && k + 2 < narg) {
      mu = std::stod(arg[k + 1]);
      smin = std::stod(arg[k + 2]);
      if (mu < 0.0 || smin <= 0.0) error->all(FLERR, "pair granmix/bridge: need mu >= 0, s_min > 0");
      k += 3;
    } else if (strcmp(arg[k], "volume_radius") == 0 && k + 1 < narg) {
      // every bridge holds vfrac of a sphere of this radius (the paper: 0.1 % of the largest
      // particle of the system), instead of vfrac of the larger particle of its own pair
      rvol = std::stod(arg[k + 1]);
      if (rvol <= 0.0) error->all(FLERR, "pair granmix/bridge: volume_radius must be > 0");
      k += 2;
    } else {
      error->all(FLERR, "pair granmix/bridge: unknown keyword or missing value");
    }
  }
}

void PairGranmixBridge::coeff(int narg, char **arg)
{
  if (narg != 3 && narg != 4)
    error->all(FLERR, "Incorrect args for pair coefficients: I J cos_theta [volume_fraction]");
  if (!allocated) allocate();
  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);
  const double c = utils::numeric(FLERR, arg[2], false, lmp);
  const double vf = (narg == 4) ? utils::numeric(FLERR, arg[3], false, lmp) : 1.0e-3;
  if (c <= 0.0 || c > 1.0) error->all(FLERR, "pair granmix/bridge: cos_theta must be in (0, 1]");
  if (vf <= 0.0) error->all(FLERR, "pair granmix/bridge: volume_fraction must be > 0");
  int count = 0;
  for (int i = ilo; i <= ihi; i++)
    for (int j = MAX(jlo, i); j <= jhi; j++) {
      costh[i][j] = c;
      vfrac[i][j] = vf;
      setflag[i][j] = 1;
      count++;
    }
  if (count == 0) error->all(FLERR, "Incorrect args for pair coefficients");
}

void PairGranmixBridge::init_style()
{
  if (!atom->radius_flag) error->all(FLERR, "pair granmix/bridge requires atom attribute radius");
  if (force->newton_pair) error->all(FLERR, "pair granmix/bridge requires newton pair off");
  if (domain->triclinic) error->all(FLERR, "pair granmix/bridge requires an orthogonal box");
  int flag, cols;
  bridge_index = atom->find_custom("bridge", flag, cols);
  if (bridge_index < 0 || flag != 0 || cols == 0)
    error->all(FLERR, "pair granmix/bridge requires fix property/atom i2_bridge K ghost no");
  if (cols < max_partners)
    error->all(FLERR, "pair granmix/bridge: i2_bridge has fewer columns than max_partners");
  if (mu > 0.0) comm->ghost_velocity = 1;

  granmix::max_radius_per_type(atom, world, maxrad);
  const int n = atom->ntypes + 1;

  // Which neighbour list: a size list like the contact style's holds the pairs within
  // r_i + r_j + skin and LAMMPS shares one build between the two styles; it reaches every
  // bridge until rupture only if the skin covers the longest rupture distance. Otherwise
  // (fines with a short skin) a plain list with the cutoff r_i + r_j + s_rup does.
  double s_rup_max = 0.0;
  for (int i = 1; i < n; i++)
    for (int j = i; j < n; j++)
      if (setflag[i][j])
        s_rup_max = MAX(s_rup_max, rupture_coefficient(costh[i][j], vfrac[i][j]) *
                                       volume_radius(maxrad[i], maxrad[j]));
  size_list = neighbor->skin >= s_rup_max;
  if (size_list)
    neighbor->add_request(this, NeighConst::REQ_SIZE | NeighConst::REQ_HISTORY);
  else
    neighbor->add_request(this);
}

double PairGranmixBridge::init_one(int i, int j)
{
  if (setflag[i][j] == 0) error->all(FLERR, "All pair granmix/bridge coeffs are not set");
  costh[j][i] = costh[i][j];
  vfrac[j][i] = vfrac[i][j];
  srup_coef[i][j] = srup_coef[j][i] = rupture_coefficient(costh[i][j], vfrac[i][j]);
  f0_coef[i][j] = f0_coef[j][i] = 2.0 * MY_PI * gamma * costh[i][j];
  v_coef[i][j] = v_coef[j][i] = vfrac[i][j] * 4.0 / 3.0 * MY_PI;
  k_coef[i][j] = k_coef[j][i] = 0.5 * std::sqrt(2.0 / v_coef[i][j]);
  // size list: the contact style's cutoff (r_i + r_j + skin already covers every bridge);
  // plain list: contact + the longest rupture distance of the pair
  if (size_list) return maxrad[i] + maxrad[j];
  return maxrad[i] + maxrad[j] + srup_coef[i][j] * volume_radius(maxrad[i], maxrad[j]);
}

// Partner lists are compact: IDs fill slots from 0 and the first 0 ends the
// list, so a lookup costs the number of bridges of the atom, not max_partners.
int PairGranmixBridge::find_partner(int *list, tagint t) const
{
  for (int k = 0; k < max_partners; k++) {
    if (list[k] == t) return k;
    if (list[k] == 0) return -1;
  }
  return -1;
}

int PairGranmixBridge::free_slot(int *list) const
{
  for (int k = 0; k < max_partners; k++)
    if (list[k] == 0) return k;
  return -1;
}

void PairGranmixBridge::remove_partner(int *list, int slot) const
{
  int last = slot;
  while (last + 1 < max_partners && list[last + 1] != 0) last++;
  list[slot] = list[last];
  list[last] = 0;
}

// Bridge i-j ruptures: drop it from the owned partner lists, book the work it did.
void PairGranmixBridge::rupture(int **partners, int i, int j, int slot, bool jlocal, double ri,
                                double rj)
{
  tagint *tag = atom->tag;
  remove_partner(partners[i], slot);
  if (jlocal) {
    const int sj = find_partner(partners[j], tag[i]);
    if (sj >= 0) remove_partner(partners[j], sj);
  }
  const int ti = atom->type[i], tj = atom->type[j];
  const double rmax = volume_radius(ri, rj);
  const double V = v_coef[ti][tj] * rmax * rmax * rmax;
  const double s_rup = srup_coef[ti][tj] * rmax;
  const double Reff = 2.0 * ri * rj / (ri + rj);
  const double w = jlocal ? 1.0 : 0.5;
  n_broken += w;
  e_ruptured += w * f0_coef[ti][tj] * Reff * willett_work_factor(0.5 * std::sqrt(Reff / V), 0.0, s_rup);
}

// More partners than the geometry allows: spheres are being driven into each other (a run
// going unstable) or max_partners is too small. Either way the run must stop, naming the step.
void PairGranmixBridge::overflow(tagint atom_id) const
{
  error->one(FLERR, "pair granmix/bridge: atom {} has more than {} bridges at step {}: spheres are "
             "driven into each other (unstable timestep?) or max_partners is too small", atom_id,
             max_partners, update->ntimestep);
}

void PairGranmixBridge::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);

  double **x = atom->x, **v = atom->v, **f = atom->f;
  double *radius = atom->radius;
  int *type = atom->type;
  tagint *tag = atom->tag;
  const int nlocal = atom->nlocal;
  int **partners = atom->iarray[bridge_index];
  const int np = max_partners;

  // Partners are atom IDs, so in a thin periodic slab a pair also meets far images of j
  // in the neighbour list: only the nearest image carries the bridge. With an orthogonal
  // box that image is the one within half a period along every periodic axis.
  const double hx = domain->xperiodic ? domain->prd_half[0] : INFINITY;
  const double hy = domain->yperiodic ? domain->prd_half[1] : INFINITY;
  const double hz = domain->zperiodic ? domain->prd_half[2] : INFINITY;

  const int inum = list->inum;
  int *ilist = list->ilist, *numneigh = list->numneigh, **firstneigh = list->firstneigh;
  double n_active = 0.0;

  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const int itype = type[i];
    const double xi = x[i][0], yi = x[i][1], zi = x[i][2];
    const double ri = radius[i];
    int *pi = partners[i];
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    double fxi = 0.0, fyi = 0.0, fzi = 0.0;
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double dx = xi - x[j][0], dy = yi - x[j][1], dz = zi - x[j][2];
      const double rsq = dx * dx + dy * dy + dz * dz;
      const double rj = radius[j];
      const double radsum = ri + rj;
      const tagint tj = tag[j];
      int slot = -1;
      for (int k = 0; k < np && pi[k] != 0; k++)     // compact list: the first 0 ends it
        if (pi[k] == tj) { slot = k; break; }
      const int jtype = type[j];
      const bool jlocal = j < nlocal;
      if (slot < 0) {
        if (rsq > radsum * radsum) continue;    // apart and unbridged: the common, cheap case
        slot = free_slot(pi);                   // surfaces touch: a bridge forms
        if (slot < 0)
          overflow(tag[i]);
        pi[slot] = tj;
        if (jlocal) {
          const int sj = free_slot(partners[j]);
          if (sj < 0)
            overflow(tj);
          partners[j][sj] = tag[i];
        }
        n_formed += jlocal ? 1.0 : 0.5;
      } else if (std::fabs(dx) > hx || std::fabs(dy) > hy || std::fabs(dz) > hz) {
        continue;                               // a far periodic image of a bridged partner
      }

      const double rmax = volume_radius(ri, rj);               // the larger radius, or rvol
      const double s_rup = srup_coef[itype][jtype] * rmax;    // (1 + theta/2) V^(1/3)
      const double rup = radsum + s_rup;
      if (rsq > rup * rup) {          // stretched past rupture: the bridge is gone
        rupture(partners, i, j, slot, jlocal, ri, rj);
        continue;
      }
      n_active += jlocal ? 1.0 : 0.5;
      // Willett: F = 2 pi Reff gamma cos / (1 + 2.1 k S + 10 (k S)^2), k = sqrt(Reff / V) / 2,
      // Reff = 2 ri rj / (ri + rj), V = v_coef rmax^3; written with two divisions and two roots
      // (this loop is most of the wet step's extra cost)
      const double rr = ri * rj;
      const double r = std::sqrt(rsq);
      const double S = r - radsum;
      const double Sc = S > 0.0 ? S : 0.0;
      const double Sp = k_coef[itype][jtype] * std::sqrt(rr / (radsum * rmax * rmax * rmax)) * Sc;
      const double denom = (1.0 + 2.1 * Sp + 10.0 * Sp * Sp) * radsum * r;
      double fpair;                   // f_i += dx * fpair; < 0 attracts
      if (mu > 0.0) {                 // Nase et al. viscous normal force, regularised at s_min
        // F = 6 pi mu R*^2 v_n / max(S, s_min), R* = ri rj / (ri + rj), v_n > 0 when separating;
        // capillary and viscous terms over one common denominator: one division per bridge
        const double vdx = v[i][0] - v[j][0], vdy = v[i][1] - v[j][1], vdz = v[i][2] - v[j][2];
        const double vis_den = radsum * radsum * rsq * (S > smin ? S : smin);
        fpair = -(2.0 * f0_coef[itype][jtype] * rr * vis_den +
                  6.0 * MY_PI * mu * rr * rr * (dx * vdx + dy * vdy + dz * vdz) * denom) /
            (denom * vis_den);
      } else {
        fpair = -2.0 * f0_coef[itype][jtype] * rr / denom;
      }

      fxi += dx * fpair;
      fyi += dy * fpair;
      fzi += dz * fpair;
      if (jlocal) {
        f[j][0] -= dx * fpair;
        f[j][1] -= dy * fpair;
        f[j][2] -= dz * fpair;
      }
      if (evflag) {
        // bridge energy: minus the work it would still do until rupture
        double evdwl = 0.0;
        if (eflag) {
          const double Reff = 2.0 * rr / radsum;
          const double F0 = f0_coef[itype][jtype] * Reff;
          const double k = 0.5 * std::sqrt(Reff / (v_coef[itype][jtype] * rmax * rmax * rmax));
          evdwl = -F0 * willett_work_factor(k, Sc, s_rup) - (S < 0 ? F0 * (-S) : 0.0);
        }
        ev_tally(i, j, nlocal, 0, evdwl, 0.0, fpair, dx, dy, dz);
      }
    }
    f[i][0] += fxi;
    f[i][1] += fyi;
    f[i][2] += fzi;
  }
  pvector[0] = n_active;
  pvector[1] = n_formed;
  pvector[2] = n_broken;
  pvector[3] = e_ruptured;
}

// restart: settings and coefficients, so `read_restart` rebuilds the hybrid style whole
// (and the granular contact history with it); partner lists travel in fix property/atom.
void PairGranmixBridge::write_restart_settings(FILE *fp)
{
  for (double v : {gamma, mu, smin}) granmix::write_value(fp, v);
  granmix::write_value(fp, max_partners);
  granmix::write_value(fp, rvol);
}

void PairGranmixBridge::read_restart_settings(FILE *fp)
{
  for (double *v : {&gamma, &mu, &smin}) granmix::read_value(fp, *v, comm->me, world, error);
  granmix::read_value(fp, max_partners, comm->me, world, error);
  granmix::read_value(fp, rvol, comm->me, world, error);
}

void PairGranmixBridge::write_restart(FILE *fp)
{
  write_restart_settings(fp);
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) {
      granmix::write_value(fp, setflag[i][j]);
      if (setflag[i][j]) {
        granmix::write_value(fp, costh[i][j]);
        granmix::write_value(fp, vfrac[i][j]);
      }
    }
}

void PairGranmixBridge::read_restart(FILE *fp)
{
  read_restart_settings(fp);
  allocate();
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) {
      granmix::read_value(fp, setflag[i][j], comm->me, world, error);
      if (setflag[i][j]) {
        granmix::read_value(fp, costh[i][j], comm->me, world, error);
        granmix::read_value(fp, vfrac[i][j], comm->me, world, error);
      }
    }
}

void *PairGranmixBridge::extract(const char *str, int &dim)
{
  dim = 2;
  if (strcmp(str, "cos_theta") == 0) return (void *) costh;
  return nullptr;
}
