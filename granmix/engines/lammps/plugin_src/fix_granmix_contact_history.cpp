/* granmix: stores granmix/contact's per-entry history into the atoms, see fix_granmix_contact_history.h */

#include "fix_granmix_contact_history.h"

#include "force.h"
#include "output.h"
#include "pair_granmix_contact.h"
#include "update.h"

using namespace LAMMPS_NS;
using namespace FixConst;

FixGranmixContactHistory::FixGranmixContactHistory(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg)
{
  nevery = 1;
}

int FixGranmixContactHistory::setmask() { return PRE_EXCHANGE | END_OF_STEP; }

void FixGranmixContactHistory::store()
{
  auto *pair = dynamic_cast<PairGranmixContact *>(force->pair_match("granmix/contact", 1, 0));
  if (pair) pair->store_history();
}

void FixGranmixContactHistory::setup_pre_exchange() { store(); }

void FixGranmixContactHistory::pre_exchange() { store(); }

void FixGranmixContactHistory::end_of_step()
{
  if (output->next_restart == update->ntimestep) store();
}

void FixGranmixContactHistory::post_run() { store(); }
