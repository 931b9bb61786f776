// liggghts-sinter: fix sinter/restart_forces (see the header; A67)

#include "fix_sinter_restart_forces.h"
#include "atom.h"
#include "comm.h"
#include "error.h"
#include "memory.h"
#include "modify.h"
#include "update.h"
#include <cstring>
#include <string>

using namespace LAMMPS_NS;
using namespace FixConst;

FixSinterRestartForces::FixSinterRestartForces(LAMMPS *lmp, int narg, char **arg) :
  Fix(lmp, narg, arg), saved_(NULL), written_step_(-1.0)
{
  if (narg != 3) error->all(FLERR, "fix sinter/restart_forces takes no arguments: fix ID all sinter/restart_forces");
  if (igroup != 0) error->all(FLERR, "fix sinter/restart_forces must be defined for group all");
  if (!atom->torque_flag) error->all(FLERR, "fix sinter/restart_forces needs atoms with torque (atom_style granular)");
  restart_global = 1;
  restart_peratom = 1;
  grow_arrays(atom->nmax);
  atom->add_callback(0);      // grow, copy, exchange
  atom->add_callback(1);      // restart
}

FixSinterRestartForces::~FixSinterRestartForces()
{
  atom->delete_callback(id, 0);
  atom->delete_callback(id, 1);
  memory->destroy(saved_);
}

int FixSinterRestartForces::setmask()
{
  return 0;     // setup only, which every fix gets
}

void FixSinterRestartForces::init()
{
  // the setup of a force-changing fix defined later (post_force) would add to the restored forces
  bool after = false;
  for (int i = 0; i < modify->nfix; i++) {
    if (modify->fix[i] == this) after = true;
    else if (after && (modify->fmask[i] & POST_FORCE)) {
      std::string msg = std::string("fix sinter/restart_forces must be defined after fix ") + modify->fix[i]->id +
                        " (" + modify->fix[i]->style + "), which changes the forces: its setup restores them";
      error->all(FLERR, msg.c_str());
    }
  }
}

// The setup of the run that continues from the restart file: the forces of the written step
// (every rank read the step with the global data, and every atom its forces with the per-atom data)
void FixSinterRestartForces::setup(int)
{
  if (static_cast<double>(update->ntimestep) == written_step_) {
    double **f = atom->f, **torque = atom->torque;
    for (int i = 0; i < atom->nlocal; i++)
      for (int d = 0; d < 3; d++) {
        f[i][d] = saved_[i][d];
        torque[i][d] = saved_[i][3 + d];
      }
  }
  written_step_ = -1.0;       // once: later runs recompute their forces as every run does
}

void FixSinterRestartForces::grow_arrays(int nmax)
{
  memory->grow(saved_, nmax, NVALUES, "sinter/restart_forces:saved");
}

void FixSinterRestartForces::copy_arrays(int i, int j, int)
{
  for (int k = 0; k < NVALUES; k++) saved_[j][k] = saved_[i][k];
}

int FixSinterRestartForces::pack_exchange(int i, double *buf)
{
  for (int k = 0; k < NVALUES; k++) buf[k] = saved_[i][k];
  return NVALUES;
}

int FixSinterRestartForces::unpack_exchange(int nlocal, double *buf)
{
  for (int k = 0; k < NVALUES; k++) saved_[nlocal][k] = buf[k];
  return NVALUES;
}

// written at the end of a step: atom->f and torque are that step's forces, all fixes included
int FixSinterRestartForces::pack_restart(int i, double *buf)
{
  buf[0] = NVALUES + 1;
  for (int d = 0; d < 3; d++) {
    buf[1 + d] = atom->f[i][d];
    buf[4 + d] = atom->torque[i][d];
  }
  return NVALUES + 1;
}

void FixSinterRestartForces::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int i = 0; i < nth; i++) m += static_cast<int>(extra[nlocal][m]);
  if (static_cast<int>(extra[nlocal][m]) != NVALUES + 1)
    error->one(FLERR, "fix sinter/restart_forces: the restart file's per-atom data of this fix have another layout");
  m++;
  for (int k = 0; k < NVALUES; k++) saved_[nlocal][k] = extra[nlocal][m++];
}

int FixSinterRestartForces::size_restart(int)
{
  return NVALUES + 1;
}

int FixSinterRestartForces::maxsize_restart()
{
  return NVALUES + 1;
}

void FixSinterRestartForces::write_restart(FILE *fp)
{
  if (comm->me != 0) return;
  // a file written between runs (the write_restart command) gives none: the next run of the
  // uninterrupted script recomputes its forces at its setup too
  const double step = update->whichflag == 1 ? static_cast<double>(update->ntimestep) : -1.0;
  const int size = static_cast<int>(sizeof(double));     // bytes of the fix's global data
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(&step, sizeof(double), 1, fp);
}

void FixSinterRestartForces::restart(char *buf)
{
  written_step_ = reinterpret_cast<double *>(buf)[0];
}

double FixSinterRestartForces::memory_usage()
{
  return static_cast<double>(atom->nmax) * NVALUES * sizeof(double);
}
