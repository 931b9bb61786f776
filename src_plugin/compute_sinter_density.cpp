/* ----------------------------------------------------------------------
   liggghts-sinter: compute sinter/density (see the header)
------------------------------------------------------------------------- */

#include "compute_sinter_density.h"
#include "atom.h"
#include "density_measure.h"
#include "domain.h"
#include "error.h"
#include "fix_sinter_temperature.h"
#include "input.h"
#include "modify.h"
#include "program_args.h"
#include "update.h"
#include "variable.h"
#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;

namespace {
const char *NAME = "compute sinter/density";
}

ComputeSinterDensity::ComputeSinterDensity(LAMMPS *lmp, int &iarg, int narg, char **arg) :
  Compute(lmp, iarg, narg, arg), fix_id_(NULL), volume_var_(NULL), fixT_(NULL), ivar_(-1)
{
  scalar_flag = vector_flag = 1;
  size_vector = 5;
  extscalar = extvector = 0;

  const int ntypes = atom->ntypes;
  if (iarg + 2 + ntypes > narg || strcmp(arg[iarg + 1], "density") != 0) {
    char msg[256];
    snprintf(msg, sizeof(msg), "%s: syntax is 'compute ID group sinter/density TEMPFIX density rho1 .. rho%d "
                               "[volume box|v_NAME]' (one density per atom type)", NAME, ntypes);
    error->all(FLERR, msg);
  }
  fix_id_ = new char[strlen(arg[iarg]) + 1];
  strcpy(fix_id_, arg[iarg]);
  rho0_.assign(ntypes + 1, 0.0);
  for (int t = 1; t <= ntypes; ++t) {
    rho0_[t] = LIGGGHTS_SINTER::parse_number(error, NAME, arg[iarg + 1 + t], "density");
    if (rho0_[t] < 0.0 || rho0_[t] > 1e5) {
      char msg[200];
      snprintf(msg, sizeof(msg), "%s: density of type %d is %g kg/m^3, must be in [0, 1e5] (0 = leave out)", NAME, t, rho0_[t]);
      error->all(FLERR, msg);
    }
  }
  iarg += 2 + ntypes;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "volume") == 0 && iarg + 1 < narg) {
      if (strncmp(arg[iarg + 1], "v_", 2) == 0) {
        volume_var_ = new char[strlen(arg[iarg + 1])];
        strcpy(volume_var_, arg[iarg + 1] + 2);
      } else if (strcmp(arg[iarg + 1], "box") != 0) {
        error->all(FLERR, "compute sinter/density: volume must be 'box' or v_NAME (an equal-style variable)");
      }
      iarg += 2;
    } else {
      char msg[200];
      snprintf(msg, sizeof(msg), "%s: unknown or incomplete keyword '%s'", NAME, arg[iarg]);
      error->all(FLERR, msg);
    }
  }
  vector = new double[size_vector];
}

ComputeSinterDensity::~ComputeSinterDensity()
{
  delete[] fix_id_;
  delete[] volume_var_;
  delete[] vector;
}

void ComputeSinterDensity::init()
{
  const int ifix = modify->find_fix(fix_id_);
  if (ifix < 0 || strcmp(modify->fix[ifix]->style, "sinter/temperature") != 0) {
    char msg[256];
    snprintf(msg, sizeof(msg), "%s: '%s' is not the ID of a fix sinter/temperature", NAME, fix_id_);
    error->all(FLERR, msg);
  }
  fixT_ = static_cast<FixSinterTemperature *>(modify->fix[ifix]);
  if (volume_var_) {
    ivar_ = input->variable->find(volume_var_);
    if (ivar_ < 0 || !input->variable->equalstyle(ivar_)) {
      char msg[256];
      snprintf(msg, sizeof(msg), "%s: volume variable '%s' does not exist or is not equal-style", NAME, volume_var_);
      error->all(FLERR, msg);
    }
  }
}

double ComputeSinterDensity::compute_scalar()
{
  compute_vector();
  return scalar;
}

void ComputeSinterDensity::compute_vector()
{
  invoked_vector = update->ntimestep;
  const int ntypes = atom->ntypes;
  const double T = fixT_->temperature();
  const double dT = T - fixT_->reference_temperature();

  // solid volume per type at T, and back at room temperature
  std::vector<double> local(2 * (ntypes + 1), 0.0), total(2 * (ntypes + 1), 0.0);
  const double *radius = atom->radius;
  const int *type = atom->type, *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; ++i) {
    if (!(mask[i] & groupbit) || rho0_[type[i]] == 0.0) continue;
    local[type[i]] += 4.0 * M_PI / 3.0 * radius[i] * radius[i] * radius[i];
  }
  MPI_Allreduce(&local[0], &total[0], ntypes + 1, MPI_DOUBLE, MPI_SUM, world);

  std::vector<SinterLaw::Phase> phases;
  double V_solid = 0.0;
  for (int t = 1; t <= ntypes; ++t) {
    if (rho0_[t] == 0.0 || total[t] == 0.0) continue;
    const double g = 1.0 + fixT_->expansion_coefficient(t) * dT;
    SinterLaw::Phase p = {rho0_[t], fixT_->expansion_coefficient(t), total[t] / (g * g * g)};
    phases.push_back(p);
    V_solid += total[t];
  }
  const double V = volume_var_ ? input->variable->compute_equal(ivar_) : domain->xprd * domain->yprd * domain->zprd;
  if (!(V > 0.0)) error->all(FLERR, "compute sinter/density: specimen volume is not > 0");
  const double rho_theo = SinterLaw::theoretical_density(phases, dT);
  const double bulk = SinterLaw::specimen_mass(phases) / V;
  vector[0] = SinterLaw::relative_density(bulk, rho_theo);
  scalar = vector[0];                    // scalar and vector come together: both current
  invoked_scalar = update->ntimestep;
  vector[1] = rho_theo;
  vector[2] = bulk;
  vector[3] = V;
  vector[4] = V_solid;
}
