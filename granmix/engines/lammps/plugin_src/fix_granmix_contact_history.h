/* granmix: when granmix/contact's per-entry contact history goes back into the atoms.

   Created by pair granmix/contact (ID GRANMIX_CONTACT_HISTORY), never by a deck. Between
   neighbour-list builds the pair loop keeps each contact's history in its list entry; the
   atoms' slots (fix property/atom) must hold it whenever atoms leave their rank or are
   reordered (pre_exchange, in fix order: the pair style creates this fix when it is itself
   created, so it comes before a deck's fix balance), when a restart file is written
   (end_of_step of a restart step, before the output) and when a run ends (post_run, for
   write_restart or a later run). */

#ifndef LMP_FIX_GRANMIX_CONTACT_HISTORY_H
#define LMP_FIX_GRANMIX_CONTACT_HISTORY_H

#include "fix.h"

namespace LAMMPS_NS {

class FixGranmixContactHistory : public Fix {
 public:
  FixGranmixContactHistory(class LAMMPS *, int, char **);
  int setmask() override;
  void setup_pre_exchange() override;
  void pre_exchange() override;
  void end_of_step() override;
  void post_run() override;

 private:
  void store();
};

}    // namespace LAMMPS_NS

#endif
