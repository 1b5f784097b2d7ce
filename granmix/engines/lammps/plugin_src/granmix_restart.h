/* granmix: one value of a pair style's restart section, for both granmix styles: written with
   fwrite, read on rank 0 and broadcast to every rank. */

#ifndef LMP_GRANMIX_RESTART_H
#define LMP_GRANMIX_RESTART_H

#include "error.h"
#include "utils.h"

#include <cstdio>
#include <mpi.h>
#include <type_traits>

namespace LAMMPS_NS {
namespace granmix {

template <class T> void write_value(FILE *fp, const T &v) { fwrite(&v, sizeof(T), 1, fp); }

template <class T> void read_value(FILE *fp, T &v, int me, MPI_Comm world, Error *error)
{
  if (me == 0) utils::sfread(FLERR, &v, sizeof(T), 1, fp, nullptr, error);
  MPI_Bcast(&v, 1, std::is_same<T, int>::value ? MPI_INT : MPI_DOUBLE, 0, world);
}

}    // namespace granmix
}    // namespace LAMMPS_NS

#endif
