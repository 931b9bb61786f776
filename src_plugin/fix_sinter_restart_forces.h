/* ----------------------------------------------------------------------
   liggghts-sinter: fix sinter/restart_forces

   fix ID all sinter/restart_forces

   Carries each particle's force and torque of the step a restart file is written at into that
   file, and gives them back at the setup of the run that continues from it, so that a resumed
   run takes exactly the steps the uninterrupted one takes (A67). Without it the setup of the
   resumed run recomputes the forces, with the full-step velocities instead of the half-step ones
   the uninterrupted step used (velocity Verlet): the damping forces differ, and the sintering
   hold amplifies the difference in some necks.
   Define it after every fix that changes forces (its setup must be the last to touch them), after
   read_restart with the same ID as in the run that wrote the file. Without restart data (a new
   run), from a file written between runs (write_restart: the uninterrupted script recomputes the
   forces at the next run's setup too), or at a setup on another step than the one the file was
   written at, it does nothing.
   ERROR when the restart data do not belong to this fix (another layout).
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
FixStyle(sinter/restart_forces,FixSinterRestartForces)
#else

#ifndef LMP_FIX_SINTER_RESTART_FORCES_H
#define LMP_FIX_SINTER_RESTART_FORCES_H

#include "fix.h"

namespace LAMMPS_NS {

class FixSinterRestartForces : public Fix {
public:
  FixSinterRestartForces(class LAMMPS *, int, char **);
  ~FixSinterRestartForces();
  int setmask();
  void init();
  void setup(int);

  void grow_arrays(int);
  void copy_arrays(int, int, int);
  int pack_exchange(int, double *);
  int unpack_exchange(int, double *);
  int pack_restart(int, double *);
  void unpack_restart(int, int);
  int size_restart(int);
  int maxsize_restart();
  void write_restart(FILE *);
  void restart(char *);
  double memory_usage();

private:
  enum { NVALUES = 6 };            // fx fy fz tx ty tz
  double **saved_;                 // per atom: force and torque read from the restart file
  double written_step_;            // the step of the restart file's forces (-1: none, or given back)
};

}

#endif
#endif
