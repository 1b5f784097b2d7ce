/* granmix: the rotating drum wall, a cylinder about z through the origin (LAMMPS fix plugin).

   fix ID group granmix/drum R E restitution poisson friction [rotate omega t0]

   Spheres inside the cylinder of radius R touch it where their surface reaches it. The contact
   law is granmix/contact's Hertz-Mindlin (granmix_hertz_mindlin.h) with the wall as a body of
   the same material, infinite mass and the radius -2R that LAMMPS' region cylinder gives its
   inner face (and the sphere's radius as the lever arm of the tangential force), so that it reproduces `fix wall/gran/region granular hertz/material ...` on a
   `region cylinder z ... side in rotate` (its reference in granmix's tests). The wall turns
   at omega (rad/s, counter-clockwise about +z) once the simulated time has passed t0, and is
   at rest before. Why not those fixes: the region re-evaluates its rotation for every atom and
   step (about a tenth of a drum run), and fix wall/gran zcylinder `shear` adds each touching
   atom's wall velocity to the next (LAMMPS 2025.7.22: vwall `+=` inside the atom loop).

   State: each atom's tangential displacement against the wall (3 values), which migrates with
   the atom and goes into restart files (re-state the fix with the same ID after read_restart). */

#ifndef LMP_FIX_GRANMIX_DRUM_H
#define LMP_FIX_GRANMIX_DRUM_H

#include "fix.h"

namespace LAMMPS_NS {

class FixGranmixDrum : public Fix {
 public:
  FixGranmixDrum(class LAMMPS *, int, char **);
  ~FixGranmixDrum() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void post_force(int) override;
  double compute_scalar() override;
  double memory_usage() override;
  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;

 protected:
  double radius_drum, omega, t0;
  double kn, kt, damp, friction;
  double **shear;            // per atom: tangential displacement against the wall
  double n_touching;
};

}    // namespace LAMMPS_NS

#endif
