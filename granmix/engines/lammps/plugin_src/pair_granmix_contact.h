/* granmix: Hertz-Mindlin contact and the hysteretic liquid bridge in one pair loop
   (LAMMPS pair style plugin).

   pair_style granmix/contact max_partners [bridge gamma [viscosity mu s_min] [volume_radius R]]
   pair_coeff I J E restitution poisson friction [cos_theta [volume_fraction]]

   The contact law is the one pair granular computes for
   `hertz/material E e nu tangential mindlin NULL 1.0 mu damping coeff_restitution`
   (its reference in granmix's tests): Hertz normal force k_n a delta with
   k_n = 4/3 E/(2(1-nu^2)), a = sqrt(R* delta); damping eta_n = d sqrt(m* k_n a) with
   d = sqrt(5) |ln e| / sqrt(pi^2 + ln^2 e), so every type pair of a mixture gets its own
   restitution; Mindlin tangential spring k_t a (k_t = 8 G*) on the stored tangential
   displacement, projected onto the tangent plane each step with its length kept, damping
   eta_t = eta_n, Coulomb limit mu |F_n|. With `bridge`, the same loop adds the Willett
   capillary force of granmix/bridge: a bridge forms when surfaces touch and pulls until
   Lian's rupture distance. Without it no bridge is stored or computed.

   State: between neighbour-list builds, each list entry holds its own contact history (held
   or not, tangential displacement), read and written in list order by the pair loop. The
   atoms hold it across builds: one slot per contact (dry) or bridge (wet) in `fix
   property/atom i2_contact K d2_shear 3K ghost no` (partner atom ID and tangential
   displacement), which migrates with atoms and goes into restart files. Each atom keeps its
   own copy (the partner's holds the negated displacement); a pair across ranks is computed on
   both, each updating its own. The entries are stored into the atoms' slots before atoms move
   between ranks or are reordered, before a restart file is written and at the end of a run
   (fix GRANMIX_CONTACT_HISTORY, which the pair style creates), and read back after the next
   build. A pair of local atoms that meet across a periodic boundary, which newton off lists
   once from each side, is computed once, by the atom with the smaller ID, for both.
   The pair loop runs in three passes: a branch-free pass over the flat entries sorts out those
   that touch and those that hold a contact or bridge while apart; the second computes the
   contacts (and the bridge at contact), the third ends dry contacts whose spheres parted and
   computes the stretched bridges and ruptures, so that
   neither law branches on touching per entry.
   Requires newton_pair off, an atom map and an orthogonal box. */

#ifndef LMP_PAIR_GRANMIX_CONTACT_H
#define LMP_PAIR_GRANMIX_CONTACT_H

#include "pair.h"

namespace LAMMPS_NS {

class PairGranmixContact : public Pair {
 public:
  PairGranmixContact(class LAMMPS *);
  ~PairGranmixContact() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_restart_settings(FILE *) override;
  void read_restart_settings(FILE *) override;
  void *extract(const char *, int &) override;
  void store_history();     // the entries' history into the atoms' slots (before atoms move)

 protected:
  int max_partners;
  int wet;                  // 1: liquid bridges (keyword `bridge`)
  double gamma, mu, smin;   // surface tension; bridge viscosity and its gap floor
  double rvol;              // > 0: every bridge holds vfrac of a sphere of this radius
  int partner_index, shear_index;
  int size_list;

  // per type pair, as given
  double **youngs, **restitution, **poisson, **friction, **costh, **vfrac;
  // per type pair, derived (init_one)
  double **kn, **kt, **damp;              // 4/3 E*, 8 G*, d(e)
  double **srup_coef, **f0_coef, **v_coef, **k_coef;
  double *maxrad;

  // The pair entries, flat, rebuilt with the neighbour list: i, j, the atom that takes j's
  // force, torque and history (owner), and the entry's own history: whether it holds a contact
  // or bridge, and i's tangential displacement relative to j. The owner is j when local; for a
  // periodic image of a local atom (serial, or a rank holding both) the atom itself, and the
  // copy of the pair in the other atom's list is left out (newton off lists it twice); -1 for
  // an image of an atom another rank owns (computed there as well, each rank its own copy).
  int *ent_i, *ent_j, *ent_o, *held;
  double *hist;
  double *bridge;   // wet: per entry its rupture distance and the two radius-only factors of
                    // Willett's force, computed once per list build (the radii do not change)
  int *touch;       // this step's entries whose spheres touch
  int *apart;       // this step's entries that hold a contact or bridge whose spheres are apart
  int n_entries, entries_max;
  double *xr;       // this step's x, y, z and radius of every local and ghost atom, 32 bytes a row
  int xr_max;
  bigint entries_build;
  int entries_stored;       // 1: the atoms' slots hold what the entries hold
  char *history_fix_id;

  double n_formed, n_broken, e_ruptured;

  void allocate();
  double volume_radius(double ri, double rj) const { return rvol > 0.0 ? rvol : (ri > rj ? ri : rj); }
  int find_partner(const int *list, tagint t) const;
  void append_slot(int *list, double *shear, tagint t, const double *s, double sign, tagint owner) const;
  void compact_all();
  void load_history();
  void overflow(tagint atom_id) const;
  double work_to_rupture(double ri, double rj, double radsum, int itype, int jtype, double S_from,
                         double &F0) const;
};

}    // namespace LAMMPS_NS

#endif
