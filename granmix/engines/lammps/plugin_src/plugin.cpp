/* Registers pair styles granmix/bridge and granmix/contact, fix granmix/drum and granmix/contact's
   own fix granmix/contact/history with LAMMPS' `plugin load`.
   The wheel ships no lammpsplugin.h; this is its documented C interface. */

#include "lammps.h"
#include "pair_granmix_bridge.h"
#include "pair_granmix_contact.h"
#include "fix_granmix_contact_history.h"
#include "fix_granmix_drum.h"

extern "C" {
typedef void *(lammpsplugin_factory1)(void *);
typedef void *(lammpsplugin_factory2)(void *, int, char **);
typedef struct {
  const char *version;
  const char *style;
  const char *name;
  const char *info;
  const char *author;
  union {
    lammpsplugin_factory1 *v1;
    lammpsplugin_factory2 *v2;
  } creator;
  void *handle;
} lammpsplugin_t;
typedef void (*lammpsplugin_regfunc)(lammpsplugin_t *, void *);
void lammpsplugin_init(void *, void *, void *);
}

using namespace LAMMPS_NS;

static Pair *bridge_creator(LAMMPS *lmp) { return new PairGranmixBridge(lmp); }
static Pair *contact_creator(LAMMPS *lmp) { return new PairGranmixContact(lmp); }
static Fix *drum_creator(LAMMPS *lmp, int argc, char **argv) { return new FixGranmixDrum(lmp, argc, argv); }
static Fix *history_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixGranmixContactHistory(lmp, argc, argv);
}

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  lammpsplugin_t plugin;
  auto register_plugin = (lammpsplugin_regfunc) regfunc;
  plugin.version = static_cast<LAMMPS *>(lmp)->version;
  plugin.style = "pair";
  plugin.name = "granmix/bridge";
  plugin.info = "granmix hysteretic liquid bridge (Willett force, Lian rupture)";
  plugin.author = "granmix";
  plugin.creator.v1 = (lammpsplugin_factory1 *) &bridge_creator;
  plugin.handle = handle;
  (*register_plugin)(&plugin, lmp);

  plugin.name = "granmix/contact";
  plugin.info = "granmix Hertz-Mindlin contact with the hysteretic liquid bridge in one pair loop";
  plugin.creator.v1 = (lammpsplugin_factory1 *) &contact_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "granmix/drum";
  plugin.info = "granmix rotating drum wall (Hertz-Mindlin of granmix/contact)";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &drum_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.name = "granmix/contact/history";
  plugin.info = "granmix/contact's per-entry contact history into the atoms (created by the pair style)";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &history_creator;
  (*register_plugin)(&plugin, lmp);
}
