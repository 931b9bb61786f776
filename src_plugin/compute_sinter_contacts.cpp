/* ----------------------------------------------------------------------
   liggghts-sinter: compute sinter/contacts (see the header)
------------------------------------------------------------------------- */

#include "compute_sinter_contacts.h"
#include "atom.h"
#include "contact_census.h"
#include "error.h"
#include "fix_property_global.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "pair_gran_proxy.h"
#include "sinter_contact.h"
#include "update.h"
#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace SinterCensus;

ComputeSinterContacts::ComputeSinterContacts(LAMMPS *lmp, int &iarg, int narg, char **arg) :
  Compute(lmp, iarg, narg, arg), pair_(NULL), hist_off_(-1), Yeff_(NULL),
  flat_local_(NULL), flat_(NULL)
{
  if (iarg != narg) error->all(FLERR, "compute sinter/contacts: takes no arguments ('compute ID group sinter/contacts')");
  array_flag = 1;
  vector_flag = 1;
  size_vector = NCOLUMNS;
  extvector = 0;
  vector = new double[NCOLUMNS];
  size_array_rows = pair_rows(atom->ntypes);
  size_array_cols = NCOLUMNS;
  extarray = 0;
  memory->create(array, size_array_rows, size_array_cols, "sinter/contacts:array");
  memory->create(Yeff_, atom->ntypes + 1, atom->ntypes + 1, "sinter/contacts:Yeff");
  flat_local_ = new double[size_array_rows * NCOLUMNS];
  flat_ = new double[size_array_rows * NCOLUMNS];
}

ComputeSinterContacts::~ComputeSinterContacts()
{
  memory->destroy(array);
  memory->destroy(Yeff_);
  delete[] flat_local_;
  delete[] flat_;
  delete[] vector;
}

void ComputeSinterContacts::init()
{
  pair_ = static_cast<PairGran *>(force->pair_match("gran", 0));
  if (!pair_) error->all(FLERR, "compute sinter/contacts needs pair_style gran model sinter");
  PairGranProxy *proxy = static_cast<PairGranProxy *>(pair_);
  hist_off_ = proxy->get_history_offset(SinterLaw::HISTORY_NAMES[SinterLaw::HIST_STATE]);
  if (hist_off_ < 0)
    error->all(FLERR, "compute sinter/contacts needs pair_style gran model sinter (no sinter_state contact history)");

  // E* of Eq. (2) per type pair (the registry's Yeff is not reachable from a compute)
  const int nt = atom->ntypes;
  FixPropertyGlobal *E = static_cast<FixPropertyGlobal *>(
      modify->find_fix_property("youngsModulus", "property/global", "peratomtype", nt, 0, "compute sinter/contacts"));
  FixPropertyGlobal *nu = static_cast<FixPropertyGlobal *>(
      modify->find_fix_property("poissonsRatio", "property/global", "peratomtype", nt, 0, "compute sinter/contacts"));
  for (int i = 1; i <= nt; ++i)
    for (int j = 1; j <= nt; ++j)
      Yeff_[i][j] = SinterLaw::effective_modulus(E->compute_vector(i - 1), nu->compute_vector(i - 1),
                                                 E->compute_vector(j - 1), nu->compute_vector(j - 1));
}

void ComputeSinterContacts::compute_array()
{
  invoked_array = update->ntimestep;
  const int n = size_array_rows * NCOLUMNS;
  std::fill(flat_local_, flat_local_ + n, 0.0);

  NeighList *list = pair_->list;
  if (!list || !pair_->listgranhistory)
    error->all(FLERR, "compute sinter/contacts: no neighbour list yet (use it after a run has set up the pair style)");
  const double *const *x = atom->x;
  const double *radius = atom->radius;
  const int *type = atom->type, *mask = atom->mask, *tag = atom->tag;
  const int nlocal = atom->nlocal, ntypes = atom->ntypes;
  const bool newton = force->newton_pair;
  const int dnum = pair_->dnum();
  const double range = neighbor->contactDistanceFactor;
  static const double no_history[SinterLaw::N_HISTORY] = {0.0};   // a pair without history: compaction

  for (int ii = 0; ii < list->inum; ++ii) {
    const int i = list->ilist[ii];
    if (!(mask[i] & groupbit)) continue;
    const int *jlist = list->firstneigh[i];
    const double *hist_all = pair_->listgranhistory->firstdouble[i];
    for (int jj = 0; jj < list->numneigh[i]; ++jj) {
      const int j = jlist[jj] & NEIGHMASK;
      if (!(mask[j] & groupbit)) continue;
      if (j >= nlocal && !newton && tag[i] > tag[j]) continue;   // the other rank (or image) counts it
      const double dx = x[i][0] - x[j][0], dy = x[i][1] - x[j][1], dz = x[i][2] - x[j][2];
      const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
      const double radsum = radius[i] + radius[j];
      const double *h = hist_all ? &hist_all[dnum * jj + hist_off_] : no_history;
      const int state = SinterLaw::contact_state(h);
      if (d >= radsum && (state == SinterLaw::COMPACTION || d >= range * radsum)) continue;
      SinterLaw::ContactGeometry g;
      g.reff = SinterLaw::effective_radius(radius[i], radius[j]);
      g.rmin = SinterLaw::min_radius(radius[i], radius[j]);
      g.u = radsum - d;
      g.E = Yeff_[type[i]][type[j]];
      double *row = &flat_local_[pair_row(type[i], type[j], ntypes) * NCOLUMNS];
      row[CONTACTS] += 1.0;
      if (state == SinterLaw::SINTERING) row[SINTERING] += 1.0;
      if (state == SinterLaw::BOND) row[BONDS] += 1.0;
      row[NECK_SUM] += SinterLaw::contact_neck(h, g) / g.rmin;
      row[LENS_VOLUME] += lens_volume(radius[i], radius[j], d);
      row[ELASTIC_ENERGY] += SinterLaw::contact_elastic_energy(h, g);
    }
  }
  MPI_Allreduce(flat_local_, flat_, n, MPI_DOUBLE, MPI_SUM, world);
  std::fill(vector, vector + NCOLUMNS, 0.0);
  for (int r = 0; r < size_array_rows; ++r) {
    const double *f = &flat_[r * NCOLUMNS];
    for (int c = 0; c < NCOLUMNS; ++c) {
      array[r][c] = f[c];
      vector[c] += f[c];
    }
    array[r][NECK_SUM] = f[CONTACTS] > 0.0 ? f[NECK_SUM] / f[CONTACTS] : 0.0;
  }
  vector[NECK_SUM] = vector[CONTACTS] > 0.0 ? vector[NECK_SUM] / vector[CONTACTS] : 0.0;
}

// totals over all type pairs: the census of compute_array (one pass serves both)
void ComputeSinterContacts::compute_vector()
{
  invoked_vector = update->ntimestep;
  if (invoked_array != update->ntimestep) compute_array();
}
