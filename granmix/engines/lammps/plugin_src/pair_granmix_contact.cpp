/* granmix: Hertz-Mindlin contact and liquid bridge in one pair loop, see pair_granmix_contact.h */

#include "pair_granmix_contact.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "update.h"
#include "utils.h"

#include "granmix_bridge_law.h"
#include "granmix_hertz_mindlin.h"
#include "granmix_restart.h"

#include <cmath>
#include <cstring>
#include <mpi.h>

using namespace LAMMPS_NS;

static constexpr double MY_PI = 3.14159265358979323846;

using granmix::rupture_coefficient;
using granmix::willett_work_factor;

PairGranmixContact::PairGranmixContact(LAMMPS *lmp) : Pair(lmp)
{
  single_enable = 0;
  restartinfo = 1;
  no_virial_fdotr_compute = 1;
  finitecutflag = 1;
  max_partners = 0;
  wet = 0;
  gamma = mu = smin = rvol = 0.0;
  partner_index = shear_index = -1;
  size_list = 1;
  youngs = restitution = poisson = friction = costh = vfrac = nullptr;
  kn = kt = damp = srup_coef = f0_coef = v_coef = k_coef = nullptr;
  maxrad = nullptr;
  ent_i = ent_j = ent_o = held = touch = apart = nullptr;
  hist = xr = bridge = nullptr;
  n_entries = entries_max = xr_max = 0;
  entries_build = -1;
  entries_stored = 1;
  n_formed = n_broken = e_ruptured = 0.0;
  nextra = 4;
  pvector = new double[nextra];
  for (int k = 0; k < nextra; k++) pvector[k] = 0.0;
  // created with the pair style (pair_style or read_restart), so that it comes before the
  // deck's later fixes in pre_exchange order (fix balance moves atoms there)
  history_fix_id = utils::strdup("GRANMIX_CONTACT_HISTORY");
  if (!modify->get_fix_by_id(history_fix_id))
    modify->add_fix(std::string(history_fix_id) + " all granmix/contact/history");
}

PairGranmixContact::~PairGranmixContact()
{
  delete[] pvector;
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
    for (double **a : {youngs, restitution, poisson, friction, costh, vfrac, kn, kt, damp, srup_coef,
                       f0_coef, v_coef, k_coef})
      memory->destroy(a);
  }
  delete[] maxrad;
  for (int *a : {ent_i, ent_j, ent_o, held, touch, apart}) memory->destroy(a);
  memory->destroy(hist);
  memory->destroy(xr);
  memory->destroy(bridge);
  if (modify && modify->get_fix_by_id(history_fix_id)) modify->delete_fix(history_fix_id);
  delete[] history_fix_id;
}

void PairGranmixContact::allocate()
{
  allocated = 1;
  const int n = atom->ntypes + 1;
  memory->create(setflag, n, n, "pair:setflag");
  memory->create(cutsq, n, n, "pair:cutsq");
  for (double ***a : {&youngs, &restitution, &poisson, &friction, &costh, &vfrac, &kn, &kt, &damp,
                      &srup_coef, &f0_coef, &v_coef, &k_coef})
    memory->create(*a, n, n, "pair:granmix_contact");
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) {
      setflag[i][j] = 0;
      costh[i][j] = 1.0;
      vfrac[i][j] = 1.0e-3;
    }
  maxrad = new double[n];
}

void PairGranmixContact::settings(int narg, char **arg)
{
  if (narg < 1)
    error->all(FLERR, "Illegal pair_style granmix/contact command: max_partners "
                      "[bridge gamma [viscosity mu s_min] [volume_radius R]]");
  max_partners = utils::inumeric(FLERR, arg[0], false, lmp);
  if (max_partners < 1) error->all(FLERR, "pair granmix/contact: max_partners must be >= 1");
  wet = 0;
  gamma = mu = smin = rvol = 0.0;
  int k = 1;
  if (k < narg && strcmp(arg[k], "bridge") == 0) {
    if (k + 1 >= narg) error->all(FLERR, "pair granmix/contact: bridge needs the surface tension");
    wet = 1;
    gamma = utils::numeric(FLERR, arg[k + 1], false, lmp);
    if (gamma <= 0.0) error->all(FLERR, "pair granmix/contact: surface tension must be > 0");
    k += 2;
  }
  while (k < narg) {
    if (wet && strcmp(arg[k], "viscosity") == 0 && k + 2 < narg) {
      mu = utils::numeric(FLERR, arg[k + 1], false, lmp);
      smin = utils::numeric(FLERR, arg[k + 2], false, lmp);
      if (mu < 0.0 || smin <= 0.0) error->all(FLERR, "pair granmix/contact: need mu >= 0, s_min > 0");
      k += 3;
    } else if (wet && strcmp(arg[k], "volume_radius") == 0 && k + 1 < narg) {
      rvol = utils::numeric(FLERR, arg[k + 1], false, lmp);
      if (rvol <= 0.0) error->all(FLERR, "pair granmix/contact: volume_radius must be > 0");
      k += 2;
    } else {
      error->all(FLERR, "pair granmix/contact: unknown keyword or missing value: {}", arg[k]);
    }
  }
}

void PairGranmixContact::coeff(int narg, char **arg)
{
  const int nbridge = wet ? 1 : 0;
  if (narg < 6 + nbridge || narg > 6 + 2 * nbridge)
    error->all(FLERR, wet ? "Incorrect args for pair coefficients: I J E restitution poisson friction "
                            "cos_theta [volume_fraction]"
                          : "Incorrect args for pair coefficients: I J E restitution poisson friction");
  if (!allocated) allocate();
  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);
  const double E = utils::numeric(FLERR, arg[2], false, lmp);
  const double e = utils::numeric(FLERR, arg[3], false, lmp);
  const double nu = utils::numeric(FLERR, arg[4], false, lmp);
  const double f = utils::numeric(FLERR, arg[5], false, lmp);
  const double c = wet ? utils::numeric(FLERR, arg[6], false, lmp) : 1.0;
  const double vf = (narg == 8) ? utils::numeric(FLERR, arg[7], false, lmp) : 1.0e-3;
  if (E <= 0.0) error->all(FLERR, "pair granmix/contact: Young's modulus must be > 0");
  if (e <= 0.0 || e > 1.0) error->all(FLERR, "pair granmix/contact: restitution must be in (0, 1]");
  if (nu < 0.0 || nu >= 0.5) error->all(FLERR, "pair granmix/contact: poisson must be in [0, 0.5)");
  if (f < 0.0) error->all(FLERR, "pair granmix/contact: friction must be >= 0");
  if (c <= 0.0 || c > 1.0) error->all(FLERR, "pair granmix/contact: cos_theta must be in (0, 1]");
  if (vf <= 0.0) error->all(FLERR, "pair granmix/contact: volume_fraction must be > 0");
  int count = 0;
  for (int i = ilo; i <= ihi; i++)
    for (int j = MAX(jlo, i); j <= jhi; j++) {
      youngs[i][j] = E;
      restitution[i][j] = e;
      poisson[i][j] = nu;
      friction[i][j] = f;
      costh[i][j] = c;
      vfrac[i][j] = vf;
      setflag[i][j] = 1;
      count++;
    }
  if (count == 0) error->all(FLERR, "Incorrect args for pair coefficients");
}

void PairGranmixContact::init_style()
{
  if (!atom->radius_flag || !atom->rmass_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "pair granmix/contact requires atom style sphere");
  if (force->newton_pair) error->all(FLERR, "pair granmix/contact requires newton pair off");
  if (domain->triclinic) error->all(FLERR, "pair granmix/contact requires an orthogonal box");
  if (comm->ghost_velocity == 0)
    error->all(FLERR, "pair granmix/contact requires ghost velocities: comm_modify vel yes");
  if (atom->map_style == Atom::MAP_NONE)
    error->all(FLERR, "pair granmix/contact requires an atom map (it finds the owner of a periodic image): "
                      "atom_modify map array");
  int flag, cols;
  partner_index = atom->find_custom("contact", flag, cols);
  if (partner_index < 0 || flag != 0 || cols < max_partners)
    error->all(FLERR, "pair granmix/contact requires fix property/atom i2_contact K d2_shear 3K ghost no "
                      "with K >= max_partners");
  shear_index = atom->find_custom("shear", flag, cols);
  if (shear_index < 0 || flag != 1 || cols < 3 * max_partners)
    error->all(FLERR, "pair granmix/contact requires fix property/atom i2_contact K d2_shear 3K ghost no "
                      "with K >= max_partners");

  granmix::max_radius_per_type(atom, world, maxrad);
  const int n = atom->ntypes + 1;

  // a size list (pairs within r_i + r_j + skin) reaches every bridge until rupture only if
  // the skin covers the longest rupture distance; otherwise a plain list with that cutoff
  double s_rup_max = 0.0;
  if (wet)
    for (int i = 1; i < n; i++)
      for (int j = i; j < n; j++)
        if (setflag[i][j])
          s_rup_max = MAX(s_rup_max, rupture_coefficient(costh[i][j], vfrac[i][j]) *
                                         volume_radius(maxrad[i], maxrad[j]));
  size_list = neighbor->skin >= s_rup_max;
  if (size_list)
    neighbor->add_request(this, NeighConst::REQ_SIZE);
  else
    neighbor->add_request(this);
  entries_build = -1;
}

double PairGranmixContact::init_one(int i, int j)
{
  if (setflag[i][j] == 0) error->all(FLERR, "All pair granmix/contact coeffs are not set");
  for (double **a : {youngs, restitution, poisson, friction, costh, vfrac}) a[j][i] = a[i][j];
  const double E = youngs[i][j], nu = poisson[i][j];
  kn[i][j] = kn[j][i] = granmix::normal_stiffness(E, nu);
  kt[i][j] = kt[j][i] = granmix::tangential_stiffness(E, nu);
  damp[i][j] = damp[j][i] = granmix::restitution_damping(restitution[i][j]);
  srup_coef[i][j] = srup_coef[j][i] = rupture_coefficient(costh[i][j], vfrac[i][j]);
  f0_coef[i][j] = f0_coef[j][i] = 2.0 * MY_PI * gamma * costh[i][j];
  v_coef[i][j] = v_coef[j][i] = vfrac[i][j] * 4.0 / 3.0 * MY_PI;
  k_coef[i][j] = k_coef[j][i] = 0.5 * std::sqrt(2.0 / v_coef[i][j]);
  if (!wet || size_list) return maxrad[i] + maxrad[j];
  return maxrad[i] + maxrad[j] + srup_coef[i][j] * volume_radius(maxrad[i], maxrad[j]);
}

// Slots are compact: the partners of an atom fill slots 0..n-1 and slot n is free (0), so a
// search reads only the cache lines in use; store_history writes them so.
int PairGranmixContact::find_partner(const int *list, tagint t) const
{
  for (int k = 0; k < max_partners && list[k] != 0; k++)
    if (list[k] == t) return k;
  return -1;
}

// the next free slot of a compact list takes partner t with displacement sign * s
void PairGranmixContact::append_slot(int *list, double *shear, tagint t, const double *s, double sign,
                                     tagint owner) const
{
  int k = 0;
  while (k < max_partners && list[k] != 0) k++;
  if (k == max_partners) overflow(owner);
  list[k] = t;
  shear[3 * k] = sign * s[0];
  shear[3 * k + 1] = sign * s[1];
  shear[3 * k + 2] = sign * s[2];
}

// Every local atom's slots made compact once per run setup: restart files written by earlier
// kernels (or edited by hand) may have holes.
void PairGranmixContact::compact_all()
{
  int **partners = atom->iarray[partner_index];
  double **shear = atom->darray[shear_index];
  for (int i = 0; i < atom->nlocal; i++) {
    int *p = partners[i];
    double *s = shear[i];
    int n = 0;
    for (int k = 0; k < max_partners; k++)
      if (p[k] != 0) {
        if (k != n) {
          p[n] = p[k];
          for (int c = 0; c < 3; c++) {
            s[3 * n + c] = s[3 * k + c];
            s[3 * k + c] = 0.0;
          }
          p[k] = 0;
        }
        n++;
      }
  }
}

// After each neighbour-list build: the flat entries, each with the history its atom i holds
// for its partner, so that the pair loop reads and writes history in list order. Partners are
// atom IDs, and in a thin periodic slab a far image of a partner can be in the list as well:
// the history goes to the image nearest now (within half a period on every periodic axis),
// and a contact or bridge acts through that image until the next build. (A bridge between
// spheres about half a period apart along the slab can reach both images; through the
// stop-17 loop it moved to the other image on the step that one became the nearer.)
void PairGranmixContact::load_history()
{
  int **partners = atom->iarray[partner_index];
  double **shear = atom->darray[shear_index];
  double **x = atom->x;
  tagint *tag = atom->tag;
  const int nlocal = atom->nlocal;
  const double hx = domain->xperiodic ? domain->prd_half[0] : INFINITY;
  const double hy = domain->yperiodic ? domain->prd_half[1] : INFINITY;
  const double hz = domain->zperiodic ? domain->prd_half[2] : INFINITY;
  int total = 0;
  for (int ii = 0; ii < list->inum; ii++) total += list->numneigh[list->ilist[ii]];
  if (total > entries_max) {
    entries_max = total + total / 4 + 16;
    for (int **a : {&ent_i, &ent_j, &ent_o, &held, &touch, &apart}) {
      memory->destroy(*a);
      memory->create(*a, entries_max, "pair:granmix_contact_entries");
    }
    memory->destroy(hist);
    memory->create(hist, 3 * entries_max, "pair:granmix_contact_history");
    memory->destroy(bridge);
    if (wet) memory->create(bridge, 3 * entries_max, "pair:granmix_contact_bridge");
  }
  int e = 0;
  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    const int *jlist = list->firstneigh[i];
    for (int jj = 0; jj < list->numneigh[i]; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      int o = j;
      if (j >= nlocal) {
        o = atom->map(tag[j]);
        if (o < 0 || o >= nlocal || o == i) o = -1;
        else if (tag[i] > tag[j]) continue;      // o's own list holds this pair with i's image
      }
      ent_i[e] = i;
      ent_j[e] = j;
      ent_o[e] = o;
      const int k = find_partner(partners[i], tag[j]);
      const bool nearest = std::fabs(x[i][0] - x[j][0]) <= hx && std::fabs(x[i][1] - x[j][1]) <= hy &&
          std::fabs(x[i][2] - x[j][2]) <= hz;
      double *h = hist + 3 * e;
      held[e] = k >= 0 && nearest;
      if (held[e]) {
        const double *s = shear[i] + 3 * k;
        h[0] = s[0];
        h[1] = s[1];
        h[2] = s[2];
      } else {
        h[0] = h[1] = h[2] = 0.0;
      }
      if (wet) {
        // the same expressions as the pair loop's before (so the same roundings)
        const int it = atom->type[i], jt = atom->type[j];
        const double ri = atom->radius[i], rj = atom->radius[j], radsum = ri + rj;
        const double rmax = volume_radius(ri, rj), rr = ri * rj;
        double *b = bridge + 3 * e;
        b[0] = radsum + srup_coef[it][jt] * rmax;                              // rupture distance
        b[1] = k_coef[it][jt] * std::sqrt(rr / (radsum * rmax * rmax * rmax));  // k, times S
        b[2] = -2.0 * f0_coef[it][jt] * rr;                                     // F, times (...) radsum
      }
      e++;
    }
  }
  n_entries = e;
  entries_build = neighbor->ncalls;
}

// The entries' history into the atoms' slots: every local atom's slots are rewritten from
// the entries that hold a contact or bridge, i's displacement for i, its negation for the
// owner of j. Called by fix GRANMIX_CONTACT_HISTORY before atoms move and before restarts.
void PairGranmixContact::store_history()
{
  if (entries_stored) return;
  int **partners = atom->iarray[partner_index];
  double **shear = atom->darray[shear_index];
  tagint *tag = atom->tag;
  for (int i = 0; i < atom->nlocal; i++) {
    int *p = partners[i];
    double *s = shear[i];
    for (int k = 0; k < max_partners && p[k] != 0; k++) {
      p[k] = 0;
      s[3 * k] = s[3 * k + 1] = s[3 * k + 2] = 0.0;
    }
  }
  for (int e = 0; e < n_entries; e++) {
    if (!held[e]) continue;
    const int i = ent_i[e], j = ent_j[e], o = ent_o[e];
    append_slot(partners[i], shear[i], tag[j], hist + 3 * e, 1.0, tag[i]);
    if (o >= 0) append_slot(partners[o], shear[o], tag[i], hist + 3 * e, -1.0, tag[o]);
  }
  entries_stored = 1;
}

// More partners than the geometry allows: spheres are being driven into each other (a run
// going unstable) or max_partners is too small. Either way the run must stop, naming the step.
void PairGranmixContact::overflow(tagint atom_id) const
{
  error->one(FLERR, "pair granmix/contact: atom {} has more than {} contacts and bridges at step {}: "
             "spheres are driven into each other (unstable timestep?) or max_partners is too small",
             atom_id, max_partners, update->ntimestep);
}

// the bridge's work from gap S_from to rupture, and its force at contact F0 (only for a rupture
// or an energy tally, so not among the entry's precomputed factors)
double PairGranmixContact::work_to_rupture(double ri, double rj, double radsum, int itype, int jtype, double S_from,
                                           double &F0) const
{
  const double rmax = volume_radius(ri, rj);
  const double reff2 = 2.0 * ri * rj / radsum;     // Willett's R = 2 r_i r_j / (r_i + r_j)
  F0 = f0_coef[itype][jtype] * reff2;
  const double k = 0.5 * std::sqrt(reff2 / (v_coef[itype][jtype] * rmax * rmax * rmax));
  return F0 * willett_work_factor(k, S_from, srup_coef[itype][jtype] * rmax);
}

void PairGranmixContact::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  if (entries_build != neighbor->ncalls) {
    if (!entries_stored)      // atoms moved while the entries held history: it would be lost
      error->one(FLERR, "pair granmix/contact: neighbour lists rebuilt before the contact history was "
                        "stored into the atoms (fix GRANMIX_CONTACT_HISTORY deleted?)");
    if (entries_build < 0) compact_all();
    load_history();
  }
  entries_stored = 0;

  // the per-atom vectors as flat arrays (LAMMPS allocates each in one block): an atom's row is
  // then found without first loading its row pointer, a second random access per partner
  const double *x = atom->x[0], *v = atom->v[0], *omega = atom->omega[0];
  double *f = atom->f[0], *torque = atom->torque[0];
  double *radius = atom->radius, *rmass = atom->rmass;
  int *type = atom->type;
  const int nlocal = atom->nlocal;
  const double dt = update->dt;
  const bool history_update = update->setupflag == 0;

  double n_active = 0.0;

  // an atom's position and radius in one row (LAMMPS aligns allocations to 64 bytes, so a row
  // never straddles two cache lines): one random access per partner instead of two
  const int nall = nlocal + atom->nghost;
  if (nall > xr_max) {
    xr_max = nall + nall / 4 + 16;
    memory->destroy(xr);
    memory->create(xr, 4 * xr_max, "pair:granmix_contact_xr");
  }
  for (int i = 0; i < nall; i++) {
    xr[4 * i] = x[3 * i];
    xr[4 * i + 1] = x[3 * i + 1];
    xr[4 * i + 2] = x[3 * i + 2];
    xr[4 * i + 3] = radius[i];
  }

  // pass 1, without branches: the entries whose spheres touch, and apart from them the entries
  // that hold a contact or bridge whose spheres no longer touch (most entries are neither; a
  // branch per entry would be mispredicted about half the time). Two lists, so that neither law
  // below branches on touching / apart per entry (a wet bed holds about one stretched bridge for
  // every two contacts, in no order the predictor could learn)
  int n_touch = 0, n_apart = 0;
  for (int e = 0; e < n_entries; e++) {
    const double *pi = xr + 4 * ent_i[e], *pj = xr + 4 * ent_j[e];
    const double dx = pi[0] - pj[0], dy = pi[1] - pj[1], dz = pi[2] - pj[2];
    const double radsum = pi[3] + pj[3];
    const int t = dx * dx + dy * dy + dz * dz < radsum * radsum;
    touch[n_touch] = e;
    n_touch += t;
    apart[n_apart] = e;
    n_apart += held[e] & (t ^ 1);
  }

  // the bridge of entry e (atoms i, j) at gap S: its force along the normal from j to i (< 0
  // attracts) and, with eflag, its energy in evdwl; vn: the normal relative velocity (viscous only)
  auto bridge_force = [&](int e, int i, int j, double ri, double rj, double radsum, double S, double vn,
                          double &evdwl) {
    const double *b = bridge + 3 * e;
    // Willett: F = 2 pi R gamma cos / (1 + 2.1 k S + 10 (k S)^2), k = sqrt(R / V) / 2
    const double Sc = S > 0.0 ? S : 0.0;
    const double Sp = b[1] * Sc;
    double fcap = b[2] / ((1.0 + 2.1 * Sp + 10.0 * Sp * Sp) * radsum);
    if (mu > 0.0) {                          // Nase et al. viscous normal force, gap floored at s_min
      const double rstar = ri * rj / radsum;
      fcap -= 6.0 * MY_PI * mu * rstar * rstar * vn / (S > smin ? S : smin);
    }
    if (eflag) {
      double F0;
      const double work = work_to_rupture(ri, rj, radsum, type[i], type[j], Sc, F0);
      evdwl = -work - (S < 0 ? F0 * (-S) : 0.0);
    }
    return fcap;
  };

  // pass 2: touching entries, the Hertz-Mindlin contact and (wet) the bridge at contact
  for (int a = 0; a < n_touch; a++) {
    const int e = touch[a];
    const int i = ent_i[e], j = ent_j[e], jo = ent_o[e];
    const int itype = type[i], jtype = type[j];
    const double *pi = xr + 4 * i, *pj = xr + 4 * j;
    const double ri = pi[3], rj = pj[3];
    const double dx = pi[0] - pj[0], dy = pi[1] - pj[1], dz = pi[2] - pj[2];
    const double rsq = dx * dx + dy * dy + dz * dz;
    const double radsum = ri + rj;
    const bool jlocal = jo >= 0;             // j's force goes to atom jo
    double *xii = hist + 3 * e;              // tangential displacement of i relative to j
    if (!held[e]) {                          // surfaces touch: a contact (and bridge) starts
      held[e] = 1;
      xii[0] = xii[1] = xii[2] = 0.0;
      if (wet) n_formed += jlocal ? 1.0 : 0.5;
    }
    const double r = std::sqrt(rsq);
    const double rinv = 1.0 / r;
    const double nx = dx * rinv, ny = dy * rinv, nz = dz * rinv;
    const double delta = radsum - r;
    const double reff = ri * rj / radsum;
    const double mi = rmass[i], mj = rmass[j];
    const double meff = mi * mj / (mi + mj);
    const double *wi = omega + 3 * i, *wj = omega + 3 * j, *vi = v + 3 * i, *vj = v + 3 * j;
    const double w[3] = {ri * wi[0] + rj * wj[0], ri * wi[1] + rj * wj[1], ri * wi[2] + rj * wj[2]};
    const double vr[3] = {vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]};
    double fc[3], tc[3];
    granmix::hertz_mindlin(nx, ny, nz, delta, reff, meff, vr[0], vr[1], vr[2], w[0], w[1], w[2], kn[itype][jtype],
                           kt[itype][jtype], damp[itype][jtype], friction[itype][jtype], dt, history_update, xii,
                           fc, tc);
    double fx = fc[0], fy = fc[1], fz = fc[2];
    double evdwl = 0.0;
    if (wet) {                               // touching: the bridge holds (rupture lies beyond contact:
                                             // srup_coef > 0, coeff's cos_theta and volume_fraction)
      n_active += jlocal ? 1.0 : 0.5;
      const double fcap = bridge_force(e, i, j, ri, rj, radsum, r - radsum, vr[0] * nx + vr[1] * ny + vr[2] * nz,
                                       evdwl);
      fx += fcap * nx;
      fy += fcap * ny;
      fz += fcap * nz;
    }
    const double li = ri - 0.5 * delta, lj = rj - 0.5 * delta;   // lever arms of the tangential force
    f[3 * i] += fx;
    f[3 * i + 1] += fy;
    f[3 * i + 2] += fz;
    torque[3 * i] -= li * tc[0];
    torque[3 * i + 1] -= li * tc[1];
    torque[3 * i + 2] -= li * tc[2];
    if (jlocal) {
      f[3 * jo] -= fx;
      f[3 * jo + 1] -= fy;
      f[3 * jo + 2] -= fz;
      torque[3 * jo] -= lj * tc[0];
      torque[3 * jo + 1] -= lj * tc[1];
      torque[3 * jo + 2] -= lj * tc[2];
    }
    if (evflag) ev_tally_xyz(i, jlocal ? jo : j, nlocal, 0, evdwl, 0.0, fx, fy, fz, dx, dy, dz);
  }

  // pass 3: held entries whose spheres are apart. Dry, the contact has ended; wet, a stretched
  // bridge pulls along the normal until it ruptures, and the contact history ends
  for (int a = 0; a < n_apart; a++) {
    const int e = apart[a];
    double *xii = hist + 3 * e;
    xii[0] = xii[1] = xii[2] = 0.0;
    if (!wet) {
      held[e] = 0;
      continue;
    }
    const int i = ent_i[e], j = ent_j[e], jo = ent_o[e];
    const bool jlocal = jo >= 0;
    const double *pi = xr + 4 * i, *pj = xr + 4 * j;
    const double ri = pi[3], rj = pj[3];
    const double dx = pi[0] - pj[0], dy = pi[1] - pj[1], dz = pi[2] - pj[2];
    const double rsq = dx * dx + dy * dy + dz * dz;
    const double radsum = ri + rj;
    const double rup = bridge[3 * e];
    if (rsq > rup * rup) {                   // stretched past rupture: the bridge is gone
      held[e] = 0;
      const double wgt = jlocal ? 1.0 : 0.5;
      double F0;
      n_broken += wgt;
      e_ruptured += wgt * work_to_rupture(ri, rj, radsum, type[i], type[j], 0.0, F0);
      continue;
    }
    n_active += jlocal ? 1.0 : 0.5;
    const double r = std::sqrt(rsq);
    const double rinv = 1.0 / r;
    const double nx = dx * rinv, ny = dy * rinv, nz = dz * rinv;
    double vn = 0.0;
    if (mu > 0.0) {
      const double *vi = v + 3 * i, *vj = v + 3 * j;
      vn = (vi[0] - vj[0]) * nx + (vi[1] - vj[1]) * ny + (vi[2] - vj[2]) * nz;
    }
    double evdwl = 0.0;
    const double fcap = bridge_force(e, i, j, ri, rj, radsum, r - radsum, vn, evdwl);
    const double fx = fcap * nx, fy = fcap * ny, fz = fcap * nz;
    f[3 * i] += fx;
    f[3 * i + 1] += fy;
    f[3 * i + 2] += fz;
    if (jlocal) {
      f[3 * jo] -= fx;
      f[3 * jo + 1] -= fy;
      f[3 * jo + 2] -= fz;
    }
    if (evflag) ev_tally_xyz(i, jlocal ? jo : j, nlocal, 0, evdwl, 0.0, fx, fy, fz, dx, dy, dz);
  }
  pvector[0] = n_active;
  pvector[1] = n_formed;
  pvector[2] = n_broken;
  pvector[3] = e_ruptured;
}

// restart: settings and coefficients; partners and displacements travel in fix property/atom
void PairGranmixContact::write_restart_settings(FILE *fp)
{
  granmix::write_value(fp, max_partners);
  granmix::write_value(fp, wet);
  for (double v : {gamma, mu, smin, rvol}) granmix::write_value(fp, v);
}

void PairGranmixContact::read_restart_settings(FILE *fp)
{
  granmix::read_value(fp, max_partners, comm->me, world, error);
  granmix::read_value(fp, wet, comm->me, world, error);
  for (double *v : {&gamma, &mu, &smin, &rvol}) granmix::read_value(fp, *v, comm->me, world, error);
}

void PairGranmixContact::write_restart(FILE *fp)
{
  write_restart_settings(fp);
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) {
      granmix::write_value(fp, setflag[i][j]);
      if (setflag[i][j])
        for (double **a : {youngs, restitution, poisson, friction, costh, vfrac}) granmix::write_value(fp, a[i][j]);
    }
}

void PairGranmixContact::read_restart(FILE *fp)
{
  read_restart_settings(fp);
  allocate();
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) {
      granmix::read_value(fp, setflag[i][j], comm->me, world, error);
      if (setflag[i][j])
        for (double **a : {youngs, restitution, poisson, friction, costh, vfrac})
          granmix::read_value(fp, a[i][j], comm->me, world, error);
    }
}

void *PairGranmixContact::extract(const char *str, int &dim)
{
  dim = 2;
  if (strcmp(str, "cos_theta") == 0) return (void *) costh;
  return nullptr;
}
