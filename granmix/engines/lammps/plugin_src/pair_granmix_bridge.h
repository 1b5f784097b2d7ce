/* granmix: hysteretic pendular liquid bridge between spheres (LAMMPS pair style plugin).

   pair_style granmix/bridge gamma max_partners [viscosity mu s_min] [volume_radius R]
   pair_coeff I J cos_theta [volume_fraction]

   A bridge forms when two surfaces touch and pulls with Willett's closed form
   until the surface separation exceeds Lian's rupture distance; it never acts
   on approach. Partners are kept per atom (atom IDs) in the integer array of
   `fix property/atom i2_bridge K ghost no`, which migrates with atoms and is
   written to restart files. Requires newton_pair off: each rank updates the
   partner lists of the atoms it owns. */

#ifndef LMP_PAIR_GRANMIX_BRIDGE_H
#define LMP_PAIR_GRANMIX_BRIDGE_H

#include "pair.h"

namespace LAMMPS_NS {

class PairGranmixBridge : public Pair {
 public:
  PairGranmixBridge(class LAMMPS *);
  ~PairGranmixBridge() override;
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

 protected:
  double gamma, mu, smin;
  double rvol;           // > 0: every bridge holds vfrac of a sphere of radius rvol (the paper's rule)
  int max_partners;
  int bridge_index;
  int size_list;         // 1: shares the contact style's size list (skin >= longest rupture)
  double **costh, **vfrac;
  double **srup_coef;    // s_rup = srup_coef * max(r_i, r_j): (1 + theta/2) (vfrac 4 pi / 3)^(1/3)
  double **f0_coef;      // F0 = f0_coef * Reff = 2 pi gamma cos(theta) Reff
  double **v_coef;       // V = v_coef * max(r_i, r_j)^3
  double **k_coef;       // k = k_coef * sqrt(ri rj / ((ri + rj) rmax^3)) = sqrt(Reff / V) / 2
  double *maxrad;
  // cumulative diagnostics of this rank; `compute pair` sums pvector over ranks:
  // [1] active bridges, [2] formed, [3] broken (pairs across ranks count half on each)
  double n_formed, n_broken, e_ruptured;

  void allocate();
  // the radius whose vfrac volume a bridge holds: rvol, or the larger particle of the pair
  double volume_radius(double ri, double rj) const { return rvol > 0.0 ? rvol : (ri > rj ? ri : rj); }
  int find_partner(int *list, tagint t) const;
  int free_slot(int *list) const;
  void remove_partner(int *list, int slot) const;
  void overflow(tagint atom_id) const;
  void rupture(int **partners, int i, int j, int slot, bool jlocal, double ri, double rj);
};

}    // namespace LAMMPS_NS

#endif
