/* ----------------------------------------------------------------------
   liggghts-sinter: fix sinter/press (see the header for syntax and control law)
------------------------------------------------------------------------- */

#include "fix_sinter_press.h"
#include "die_friction.h"
#include "fix_sinter_temperature.h"
#include "input_bounds.h"
#include "program_args.h"
#include "atom.h"
#include "comm.h"
#include "compute.h"
#include "domain.h"
#include "error.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "force.h"
#include "pair.h"
#include "update.h"
#include <climits>
#include <cmath>
#include <algorithm>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {
const char *FIXNAME = "fix sinter/press";
inline double clamp(double v) { return v < -1.0 ? -1.0 : (v > 1.0 ? 1.0 : v); }
const double INTEGRAL_BAND = SinterLaw::PUNCH_INTEGRAL_BAND;   // integral action only within 5 % of gain * P of the target
}

FixSinterPress::FixSinterPress(LAMMPS *lmp, int narg, char **arg) :
  Fix(lmp, narg, arg), program_("pressure", "Pa", false, SinterLaw::MAX_PRESSURE_PA), rate_max_(0.0), gain_(0.1), pscale_(0.0), integral_time_(0.0), integral_(0.0), lateral_(LATERAL_OPEN), pair_(NULL),
  p_target_(0.0), p_measured_(0.0), strain_rate_(0.0), pfactor_(1.0), id_temp_(NULL), id_press_(NULL), pressure_(NULL),
  id_clock_(NULL), clock_fix_(NULL)
{
  rate_[0] = rate_[1] = rate_[2] = 0.0;
  vector_flag = 1;
  size_vector = 11;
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

  int iarg = 3;
  if (iarg < narg && strcmp(arg[iarg], "clock") == 0) {
    if (iarg + 1 >= narg) error->all(FLERR, "fix sinter/press: clock needs the ID of a fix sinter/temperature");
    id_clock_ = new char[strlen(arg[iarg + 1]) + 1];
    strcpy(id_clock_, arg[iarg + 1]);
    clock_fix_ = find_clock();
    iarg += 2;
  }
  iarg = LIGGGHTS_SINTER::parse_program(error, FIXNAME, iarg, narg, arg, program_, false,
                                        clock_fix_ ? &clock_fix_->schedule() : NULL);
  while (iarg < narg) {
    const char *kw = arg[iarg];
    if (strcmp(kw, "lateral") == 0 && iarg + 1 < narg) {
      lateral_ = parse_lateral(arg[iarg + 1]);
      iarg += 2;
      continue;
    }
    if (strcmp(kw, "die_friction") == 0 && iarg + 1 < narg) {   // Janssen's mean pressure (A52)
      const double beta = LIGGGHTS_SINTER::parse_number(error, FIXNAME, arg[iarg + 1], kw);
      if (!(beta >= 0.0 && beta <= 100.0)) {
        char msg[200];
        snprintf(msg, sizeof(msg), "fix sinter/press: die_friction beta (= 4 mu_w K H / D) must be in [0, 100], got %g", beta);
        error->all(FLERR, msg);
      }
      pfactor_ = SinterLaw::janssen_pressure_factor(beta);
      iarg += 2;
      continue;
    }
    double *target = NULL;
    if (strcmp(kw, "rate_max") == 0) target = &rate_max_;
    else if (strcmp(kw, "gain") == 0) target = &gain_;
    else if (strcmp(kw, "pressure_scale") == 0) target = &pscale_;
    else if (strcmp(kw, "integral") == 0) target = &integral_time_;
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
  delete[] id_clock_;
}

FixSinterTemperature *FixSinterPress::find_clock()
{
  const int i = modify->find_fix(id_clock_);
  if (i < 0 || strcmp(modify->fix[i]->style, "sinter/temperature") != 0) {
    char msg[300];
    snprintf(msg, sizeof(msg), "fix sinter/press: clock '%s' is not a fix sinter/temperature (define it first)", id_clock_);
    error->all(FLERR, msg);
  }
  return static_cast<FixSinterTemperature *>(modify->fix[i]);
}

// the program's time: the clock fix's process time, or the own simulated time
double FixSinterPress::program_time() const
{
  return clock_fix_ ? clock_fix_->current_process_time() : clock_.t;
}

int FixSinterPress::setmask()
{
  return POST_INTEGRATE | END_OF_STEP | PRE_EXCHANGE;
}

void FixSinterPress::init()
{
  const int icompute = modify->find_compute(id_press_);
  if (icompute < 0) error->all(FLERR, "fix sinter/press: its pressure compute was deleted");
  pressure_ = modify->compute[icompute];
  clock_.continue_at(update->ntimestep, update->dt);
  if (id_clock_) clock_fix_ = find_clock();

  pair_ = force->pair_match("gran", 0);
}

// On reneighbouring steps, before LIGGGHTS copies the contact histories by partner id: a particle
// touching two periodic images of the same particle (or its own image) would get one history for
// both contacts. That happens when the specimen is too small for its largest particles at the
// density reached; stop with a clear error instead of continuing with wrong forces.
void FixSinterPress::pre_exchange()
{
  if (!pair_ || !pair_->list) return;
  const NeighList *list = pair_->list;
  const double *const *x = atom->x;
  const double *radius = atom->radius;
  const int *tag = atom->tag;
  const double range = neighbor->contactDistanceFactor;
  const int nlocal = atom->nlocal;
  // (local atom, id of a touching partner) for both sides of each pair of the half list, and
  // (atom, own id) for a touch with its own image; a repeated entry is the case to stop on
  std::vector<std::pair<int, int> > touching;
  for (int i = 0; i < nlocal; ++i) touching.push_back(std::make_pair(i, tag[i]));
  for (int ii = 0; ii < list->inum; ++ii) {
    const int i = list->ilist[ii];
    for (int jj = 0; jj < list->numneigh[i]; ++jj) {
      const int j = list->firstneigh[i][jj] & NEIGHMASK;
      const double dx = x[i][0] - x[j][0], dy = x[i][1] - x[j][1], dz = x[i][2] - x[j][2];
      const double cut = range * (radius[i] + radius[j]);
      if (dx * dx + dy * dy + dz * dz >= cut * cut) continue;
      touching.push_back(std::make_pair(i, tag[j]));
      if (j < nlocal) touching.push_back(std::make_pair(j, tag[i]));
    }
  }
  std::sort(touching.begin(), touching.end());
  // one whole record (ids and radii of one pair): this rank's repeated entry of the lowest ids, then
  // the rank holding the lowest atom id of all sends its record (a reduction of each field on its own
  // would mix the pairs found on different ranks)
  double rec[4] = {0.0, 0.0, 0.0, 0.0};         // id_a, id_b, r_a, r_b
  struct { int id; int rank; } mine = {INT_MAX, comm->me}, lowest;
  int partner = INT_MAX;
  for (size_t k = 1; k < touching.size(); ++k) {
    if (touching[k] != touching[k - 1]) continue;
    const int a = tag[touching[k].first], b = touching[k].second;
    if (a > mine.id || (a == mine.id && b >= partner)) continue;
    const int jb = atom->map(b);
    mine.id = a;
    partner = b;
    rec[0] = a;
    rec[1] = b;
    rec[2] = radius[touching[k].first];
    rec[3] = jb >= 0 ? radius[jb] : 0.0;
  }
  MPI_Allreduce(&mine, &lowest, 1, MPI_2INT, MPI_MINLOC, world);
  if (lowest.id == INT_MAX) return;
  MPI_Bcast(rec, 4, MPI_DOUBLE, lowest.rank, world);
  char other[80];
  if (rec[0] == rec[1]) snprintf(other, sizeof(other), "itself");
  else snprintf(other, sizeof(other), "particle %.0f (r %.4g um)", rec[1], rec[3] * 1e6);
  char msg[600];
  snprintf(msg, sizeof(msg), "fix sinter/press: particle %.0f (r %.4g um) touches two periodic images of %s "
           "(box %g x %g x %g m): the specimen is too small for its largest particles at this density, and "
           "LIGGGHTS keeps one contact history per partner; use a larger specimen (liggghts-sinter "
           "generate --scale)", rec[0], rec[2] * 1e6, other, domain->xprd, domain->yprd, domain->zprd);
  error->all(FLERR, msg);
}

// First run: can this specimen, pressed to rho_max, come to touch two periodic images of one particle
// (A25)? The rule and the message of liggghts-sinter generate (periodic_image_rule.h), on the radii
// and box the run starts with.
void FixSinterPress::check_specimen_size()
{
  size_checked_ = true;
  const double *radius = atom->radius;
  const int *tag = atom->tag;
  double volume = 0.0, top[4] = {0.0, 0.0, 0.0, 0.0};   // r1, id1, r2, id2 of this rank
  // larger radius first, the lower id among equal radii (as the Python twin sorts)
  struct Larger {
    static bool first(double r, double id, double r_other, double id_other)
    { return r > r_other || (r == r_other && id < id_other); }
  };
  for (int i = 0; i < atom->nlocal; ++i) {
    const double r = radius[i], id = tag[i];
    volume += 4.0 / 3.0 * M_PI * r * r * r;
    if (top[1] == 0.0 || Larger::first(r, id, top[0], top[1])) {
      top[2] = top[0]; top[3] = top[1]; top[0] = r; top[1] = id;
    } else if (top[3] == 0.0 || Larger::first(r, id, top[2], top[3])) {
      top[2] = r; top[3] = id;
    }
  }
  double solid_volume = 0.0;
  MPI_Allreduce(&volume, &solid_volume, 1, MPI_DOUBLE, MPI_SUM, world);
  std::vector<double> all(4 * comm->nprocs);
  MPI_Allgather(top, 4, MPI_DOUBLE, &all[0], 4, MPI_DOUBLE, world);
  double best[4] = {0.0, 0.0, 0.0, 0.0};
  for (size_t k = 0; k < all.size(); k += 2) {
    const double r = all[k], id = all[k + 1];
    if (id == 0.0) continue;
    if (best[1] == 0.0 || Larger::first(r, id, best[0], best[1])) {
      best[2] = best[0]; best[3] = best[1]; best[0] = r; best[1] = id;
    } else if (best[3] == 0.0 || Larger::first(r, id, best[2], best[3])) {
      best[2] = r; best[3] = id;
    }
  }
  // the largest thermal expansion of the radii over the temperature program (1 without expansion)
  const FixSinterTemperature *temp = clock_fix_ ? clock_fix_ :
      static_cast<FixSinterTemperature *>(modify->find_fix_style_strict("sinter/temperature", 0));
  const double expansion = temp ? temp->largest_expansion_factor() : 1.0;
  const LIGGGHTS_SINTER::ImageCheck c = LIGGGHTS_SINTER::periodic_image_check(domain->xprd, domain->yprd,
      domain->zprd, solid_volume, best[0], best[2], rho_max_, neighbor->contactDistanceFactor, expansion);
  if (c.safe) return;
  const std::string msg = std::string("fix sinter/press: ") +
      LIGGGHTS_SINTER::image_message(c, (long)best[1], (long)best[3], best[0], best[2]) +
      "; use a larger specimen (liggghts-sinter generate names the smallest safe scale), or declare the densest "
      "state of a run that stays less dense with fix_modify " + id + " rho_max";
  error->all(FLERR, msg.c_str());
}

// stresses xx, yy, zz, compression positive (LAMMPS pressure sign), from the virial of the last force call
void FixSinterPress::measure_stresses()
{
  pressure_->compute_vector();
  for (int d = 0; d < 3; d++) stress_[d] = pressure_->vector[d];
}

void FixSinterPress::setup(int)
{
  if (!size_checked_) check_specimen_size();
  p_target_ = program_.value(program_time()) * pfactor_;
  measure_stresses();
  p_measured_ = stress_[2];
  report_to_clock();
  pressure_->addstep(update->ntimestep + 1);
}

// the clock's adaptive time scale falls while the servo's error exceeds its servo_band (A70)
void FixSinterPress::report_to_clock()
{
  if (clock_fix_) clock_fix_->servo_error(std::fabs((p_target_ - p_measured_) / (gain_ * pscale_)));
}

void FixSinterPress::end_of_step()
{
  clock_.advance(update->ntimestep, update->dt);
  p_target_ = program_.value(program_time()) * pfactor_;
  measure_stresses();
  p_measured_ = stress_[2];
  const double e = (p_target_ - p_measured_) / (gain_ * pscale_);
  // PI; anti-windup: integrate near the set point (|e| < INTEGRAL_BAND), and farther only to unwind
  // (e against I: a densification that slows, an unloading ramp, A66); integral clamped
  if (integral_time_ > 0.0 && (std::fabs(e) < INTEGRAL_BAND || e * integral_ < 0.0))
    integral_ = clamp(integral_ + e * update->dt / integral_time_);
  strain_rate_ = -rate_max_ * clamp(std::tanh(e) + integral_);
  report_to_clock();

  // die walls (x, y): rigid; 'open' lets a tensile lateral stress relax (the specimen parts from
  // the die, which cannot pull), 'free' servos the lateral stresses to zero (ejected specimen)
  // (applied in the next step's post_integrate)
  rate_[2] = strain_rate_;
  for (int d = 0; d < 2; d++) {
    const bool relax = lateral_ == LATERAL_FREE || (lateral_ == LATERAL_OPEN && stress_[d] < 0.0);
    rate_[d] = relax ? rate_max_ * std::tanh(stress_[d] / (gain_ * pscale_)) : 0.0;
  }
  pressure_->addstep(update->ntimestep + 1);
}

// The box change decided at the end of the last step, applied after this step's positions update
// and before its forces: forces always belong to the positions they were computed at, so the
// setup of a new run (read_restart, or the next stage's run) recomputes exactly the forces the
// uninterrupted run uses (A67).
void FixSinterPress::post_integrate()
{
  if (rate_[0] == 0.0 && rate_[1] == 0.0 && rate_[2] == 0.0) return;
  // scale the box lengths about the box centre, atoms remapped affinely (fix deform, remap x)
  double **x = atom->x;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++) domain->x2lamda(x[i], x[i]);
  for (int d = 0; d < 3; d++) {
    if (rate_[d] == 0.0) continue;
    const double mid = 0.5 * (domain->boxlo[d] + domain->boxhi[d]);
    const double half = 0.5 * (domain->boxhi[d] - domain->boxlo[d]) * (1.0 + rate_[d] * update->dt);
    domain->boxlo[d] = mid - half;
    domain->boxhi[d] = mid + half;
  }
  domain->set_global_box();
  domain->set_local_box();
  for (int i = 0; i < nlocal; i++) domain->lamda2x(x[i], x[i]);
}

// fix_modify ID lateral rigid|open|free: change the die between stages (e.g. free to eject)
int FixSinterPress::modify_param(int narg, char **arg)
{
  if (strcmp(arg[0], "rho_max") == 0) {       // densest rho_rel the run may reach (start check, A25)
    if (narg < 2) error->all(FLERR, "fix_modify sinter/press: rho_max needs a relative density");
    rho_max_ = LIGGGHTS_SINTER::parse_number(error, FIXNAME, arg[1], "rho_max");
    if (rho_max_ < 0.0) error->all(FLERR, "fix_modify sinter/press: rho_max must be >= 0");
    size_checked_ = false;
    return 2;
  }
  if (strcmp(arg[0], "lateral") != 0) return 0;
  if (narg < 2) error->all(FLERR, "fix_modify sinter/press: lateral needs rigid, open or free");
  lateral_ = parse_lateral(arg[1]);
  return 2;
}

int FixSinterPress::parse_lateral(const char *word)
{
  if (strcmp(word, "rigid") == 0) return LATERAL_RIGID;
  if (strcmp(word, "open") == 0) return LATERAL_OPEN;
  if (strcmp(word, "free") == 0) return LATERAL_FREE;
  char msg[200];
  snprintf(msg, sizeof(msg), "fix sinter/press: lateral must be rigid, open or free, got '%s'", word);
  error->all(FLERR, msg);
  return LATERAL_RIGID;
}

double FixSinterPress::compute_vector(int n)
{
  switch (n) {
    case 0: return p_target_;
    case 1: return p_measured_;
    case 2: return domain->zprd;
    case 3: return strain_rate_;
    case 4: return program_.segment(program_time());
    case 5: return program_time();
    case 6: return integral_;
    case 7: return stress_[0];
    case 8: return stress_[1];
    case 9: return domain->xprd;
    default: return domain->yprd;
  }
}

// the servo's integral I and the die (fix_modify lateral) go with the program time: a run restarted
// mid-stage continues the same control and die (an ejected specimen stays free)
void FixSinterPress::write_restart(FILE *fp)
{
  const double state[5] = {integral_, static_cast<double>(lateral_), rate_[0], rate_[1], rate_[2]};
  LIGGGHTS_SINTER::write_program_state(fp, comm->me, clock_, program_, state, 5);
}

void FixSinterPress::restart(char *buf)
{
  double state[5];
  LIGGGHTS_SINTER::read_program_state(error, FIXNAME, buf, clock_, program_, state, 5);
  integral_ = state[0];
  lateral_ = static_cast<int>(state[1]);
  for (int d = 0; d < 3; d++) rate_[d] = state[2 + d];     // the box change of the next step
}
