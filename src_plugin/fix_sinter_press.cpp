/* ----------------------------------------------------------------------
   liggghts-sinter: fix sinter/press (see the header for syntax and control law)
------------------------------------------------------------------------- */

#include "fix_sinter_press.h"
#include "program_args.h"
#include "atom.h"
#include "comm.h"
#include "compute.h"
#include "domain.h"
#include "error.h"
#include "modify.h"
#include "update.h"
#include <cmath>
#include <cstring>
#include <string>

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {
const char *FIXNAME = "fix sinter/press";
}

FixSinterPress::FixSinterPress(LAMMPS *lmp, int narg, char **arg) :
  Fix(lmp, narg, arg), program_("pressure", "Pa", false), rate_max_(0.0), gain_(0.1), pscale_(0.0),
  p_target_(0.0), p_measured_(0.0), strain_rate_(0.0), id_temp_(NULL), id_press_(NULL), pressure_(NULL)
{
  vector_flag = 1;
  size_vector = 6;
  global_freq = 1;
  extvector = 0;
  restart_global = 1;
  box_change_size = 1;
  no_change_box = 1;

  if (igroup != 0) error->all(FLERR, "fix sinter/press must use group all");
  if (domain->triclinic) error->all(FLERR, "fix sinter/press needs an orthogonal box");
  if (!domain->xperiodic || !domain->yperiodic || !domain->zperiodic)
    error->all(FLERR, "fix sinter/press needs a box periodic in x, y and z (boundary p p p): the die is "
                      "represented by fixed lateral box lengths, the punch by the z length");

  int iarg = LIGGGHTS_SINTER::parse_program(error, FIXNAME, 3, narg, arg, program_);
  while (iarg < narg) {
    const char *kw = arg[iarg];
    double *target = NULL;
    if (strcmp(kw, "rate_max") == 0) target = &rate_max_;
    else if (strcmp(kw, "gain") == 0) target = &gain_;
    else if (strcmp(kw, "pressure_scale") == 0) target = &pscale_;
    if (!target || iarg + 1 >= narg) {
      char msg[200];
      snprintf(msg, sizeof(msg), "fix sinter/press: unknown or incomplete keyword '%s'", kw);
      error->all(FLERR, msg);
    }
    *target = LIGGGHTS_SINTER::parse_number(error, FIXNAME, arg[iarg + 1], kw);
    if (!(*target > 0.0)) {
      char msg[200];
      snprintf(msg, sizeof(msg), "fix sinter/press: %s must be > 0, got %g", kw, *target);
      error->all(FLERR, msg);
    }
    iarg += 2;
  }
  if (rate_max_ == 0.0)
    error->all(FLERR, "fix sinter/press: give rate_max E, the largest axial strain rate [1/s] of the punch "
                      "(it depends on the time/mass scaling, see the fix documentation)");
  if (pscale_ == 0.0) pscale_ = program_.max_value();
  if (!(pscale_ > 0.0))
    error->all(FLERR, "fix sinter/press: the pressure program is zero throughout; give pressure_scale");

  // virial-only pressure compute, as fix box/relax does
  std::string idt = std::string(id) + "_temp", idp = std::string(id) + "_press";
  id_temp_ = new char[idt.size() + 1];
  strcpy(id_temp_, idt.c_str());
  id_press_ = new char[idp.size() + 1];
  strcpy(id_press_, idp.c_str());
  const char *targ[3] = {id_temp_, "all", "temp"};
  modify->add_compute(3, const_cast<char **>(targ));
  const char *parg[5] = {id_press_, "all", "pressure", id_temp_, "virial"};
  modify->add_compute(5, const_cast<char **>(parg));
}

FixSinterPress::~FixSinterPress()
{
  if (modify->find_compute(id_press_) >= 0) modify->delete_compute(id_press_);
  if (modify->find_compute(id_temp_) >= 0) modify->delete_compute(id_temp_);
  delete[] id_temp_;
  delete[] id_press_;
}

int FixSinterPress::setmask()
{
  return END_OF_STEP;
}

void FixSinterPress::init()
{
  const int icompute = modify->find_compute(id_press_);
  if (icompute < 0) error->all(FLERR, "fix sinter/press: its pressure compute was deleted");
  pressure_ = modify->compute[icompute];
  clock_.rebase(update->ntimestep);
}

// axial stress, compression positive (LAMMPS pressure sign), from the virial of the last force call
double FixSinterPress::measured_stress()
{
  pressure_->compute_vector();
  return pressure_->vector[2];
}

void FixSinterPress::setup(int)
{
  p_target_ = program_.value(clock_.t);
  p_measured_ = measured_stress();
  pressure_->addstep(update->ntimestep + 1);
}

void FixSinterPress::end_of_step()
{
  clock_.advance(update->ntimestep, update->dt);
  p_target_ = program_.value(clock_.t);
  p_measured_ = measured_stress();
  strain_rate_ = -rate_max_ * std::tanh((p_target_ - p_measured_) / (gain_ * pscale_));

  // scale the z length about the box centre, atoms remapped affinely (fix deform, remap x)
  double **x = atom->x;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++) domain->x2lamda(x[i], x[i]);
  const double factor = 1.0 + strain_rate_ * update->dt;
  const double mid = 0.5 * (domain->boxlo[2] + domain->boxhi[2]);
  const double half = 0.5 * domain->zprd * factor;
  domain->boxlo[2] = mid - half;
  domain->boxhi[2] = mid + half;
  domain->set_global_box();
  domain->set_local_box();
  for (int i = 0; i < nlocal; i++) domain->lamda2x(x[i], x[i]);

  pressure_->addstep(update->ntimestep + 1);
}

double FixSinterPress::compute_vector(int n)
{
  switch (n) {
    case 0: return p_target_;
    case 1: return p_measured_;
    case 2: return domain->zprd;
    case 3: return strain_rate_;
    case 4: return program_.segment(clock_.t);
    default: return clock_.t;
  }
}

void FixSinterPress::write_restart(FILE *fp)
{
  LIGGGHTS_SINTER::write_program_state(fp, comm->me, clock_, program_);
}

void FixSinterPress::restart(char *buf)
{
  LIGGGHTS_SINTER::read_program_state(error, FIXNAME, buf, clock_, program_);
}
