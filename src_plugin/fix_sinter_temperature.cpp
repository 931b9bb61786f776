/* ----------------------------------------------------------------------
   liggghts-sinter: fix sinter/temperature (see the header for the syntax)
------------------------------------------------------------------------- */

#include "fix_sinter_temperature.h"
#include "input_bounds.h"
#include "thermal_lag.h"
#include "program_args.h"
#include "atom.h"
#include "domain.h"
#include "comm.h"
#include "error.h"
#include "fix_property_atom.h"
#include "force.h"
#include "modify.h"
#include "update.h"
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {
const double KELVIN_OFFSET = 273.15;
const char *FIXNAME = "fix sinter/temperature";
}

FixSinterTemperature::FixSinterTemperature(LAMMPS *lmp, int narg, char **arg) :
  Fix(lmp, narg, arg), program_("temperature", "K", true, SinterLaw::MAX_TEMPERATURE_K), stage_(1), mass_scale_(0.0), T_(0.0), Tref_(293.15),
  lag_time_(0.0), grain_on_(false), G_(0.0), t_last_(0.0), adapt_on_(false), servo_error_(0.0), n_samples_(0),
  expand_(false), fix_rref_(NULL), rref_name_(NULL)
{
  scalar_flag = 1;
  vector_flag = 1;
  size_vector = 19;
  global_freq = 1;
  extscalar = 0;
  extvector = 0;
  restart_global = 1;

  const int ntypes = atom->ntypes;
  alpha_.assign(ntypes + 1, 0.0);
  std::fill(samples_t_, samples_t_ + SinterLaw::ADAPT_WINDOW, 0.0);
  std::fill(samples_lnV_, samples_lnV_ + SinterLaw::ADAPT_WINDOW, 0.0);
  int iarg = LIGGGHTS_SINTER::parse_program(error, FIXNAME, 3, narg, arg, program_, true);
  double base = 1.0, cold = 0.0, hot = 0.0, dt_real = 0.0;
  while (iarg < narg) {
    const char *kw = arg[iarg];
    if (strcmp(kw, "time_scale") == 0 && iarg + 1 < narg) {
      base = positive(arg[iarg + 1], "time_scale");
      iarg += 2;
      while (iarg + 1 < narg && (strcmp(arg[iarg], "cold") == 0 || strcmp(arg[iarg], "hot") == 0)) {
        (arg[iarg][0] == 'c' ? cold : hot) = positive(arg[iarg + 1], arg[iarg][0] == 'c' ? "time_scale cold" : "time_scale hot");
        iarg += 2;
      }
      if (iarg < narg && strcmp(arg[iarg], "adapt") == 0) {   // A70
        if (iarg + 2 >= narg)
          error->all(FLERR, "fix sinter/temperature: syntax is 'time_scale S [cold Sc] [hot Sh] adapt RATE SMAX [cold_max SMAXc] [servo_band B]' "
                            "(target strain rate [1/s of simulated time], largest scale of the hot pieces, of the cold ones, "
                            "punch error / (gain P) above which the scale falls)");
        adapt_.rate_target = LIGGGHTS_SINTER::parse_number(error, FIXNAME, arg[iarg + 1], "time_scale adapt RATE");
        adapt_.ceiling = LIGGGHTS_SINTER::parse_number(error, FIXNAME, arg[iarg + 2], "time_scale adapt SMAX");
        adapt_.ceiling_cold = adapt_.ceiling;
        adapt_on_ = adapt_.rate_target != 0.0;   // RATE 0: off
        iarg += 3;
        if (iarg < narg && strcmp(arg[iarg], "cold_max") == 0) {
          if (iarg + 1 >= narg) error->all(FLERR, "fix sinter/temperature: time_scale adapt ... cold_max needs a value (largest scale of the cold pieces)");
          adapt_.ceiling_cold = LIGGGHTS_SINTER::parse_number(error, FIXNAME, arg[iarg + 1], "time_scale adapt cold_max");
          iarg += 2;
        }
        if (iarg < narg && strcmp(arg[iarg], "servo_band") == 0) {
          if (iarg + 1 >= narg) error->all(FLERR, "fix sinter/temperature: time_scale adapt ... servo_band needs a value (punch error / (gain * P))");
          adapt_.servo_band = LIGGGHTS_SINTER::parse_number(error, FIXNAME, arg[iarg + 1], "time_scale adapt servo_band");
          iarg += 2;
        }
      }
    } else if (strcmp(kw, "mass_scale") == 0) {
      if (iarg + 2 + ntypes >= narg || strcmp(arg[iarg + 2], "density") != 0) {
        char msg[200];
        snprintf(msg, sizeof(msg), "%s: syntax is 'mass_scale M density rho1 .. rho%d' (true density per atom type, kg/m^3)", FIXNAME, ntypes);
        error->all(FLERR, msg);
      }
      mass_scale_ = positive(arg[iarg + 1], "mass_scale");
      rho_.assign(ntypes + 1, 0.0);
      for (int t = 1; t <= ntypes; ++t) rho_[t] = positive(arg[iarg + 2 + t], "mass_scale density");
      iarg += ntypes + 3;
    } else if (strcmp(kw, "timestep") == 0 && iarg + 1 < narg) {
      dt_real = positive(arg[iarg + 1], "timestep");
      iarg += 2;
    } else if (strcmp(kw, "expansion") == 0) {
      if (iarg + ntypes >= narg)
        error->all(FLERR, "fix sinter/temperature: expansion needs one coefficient [1/K] per atom type");
      for (int t = 1; t <= ntypes; ++t) {
        alpha_[t] = LIGGGHTS_SINTER::parse_number(error, FIXNAME, arg[iarg + t], "expansion");
        if (alpha_[t] < 0.0 || alpha_[t] > 1e-3) {
          char msg[200];
          snprintf(msg, sizeof(msg), "fix sinter/temperature: expansion coefficient of type %d is %g 1/K, must be in [0, 1e-3]", t, alpha_[t]);
          error->all(FLERR, msg);
        }
      }
      expand_ = true;
      iarg += ntypes + 1;
    } else if (strcmp(kw, "thermal_lag") == 0 && iarg + 1 < narg) {   // A51
      lag_time_ = positive(arg[iarg + 1], "thermal_lag tau [s of process time]");
      iarg += 2;
    } else if (strcmp(kw, "grain_growth") == 0) {                        // A50
      if (iarg + 5 >= narg)
        error->all(FLERR, "fix sinter/temperature: syntax is 'grain_growth n k0 Q G0 m' (exponent, m^n/s, J/mol, m, "
                          "mobility exponent)");
      const char *what[5] = {"grain_growth n", "grain_growth k0", "grain_growth Q", "grain_growth G0", "grain_growth m"};
      double v[5];
      for (int k = 0; k < 5; ++k) v[k] = LIGGGHTS_SINTER::parse_number(error, FIXNAME, arg[iarg + 1 + k], what[k]);
      grain_.n = v[0]; grain_.k0 = v[1]; grain_.Q = v[2]; grain_.G0 = v[3]; grain_.m = v[4];
      const char *bad = SinterLaw::check_grain_growth(grain_);
      if (*bad) error->all(FLERR, (std::string(FIXNAME) + ": " + bad).c_str());
      grain_on_ = true;
      G_ = grain_.G0;
      iarg += 6;
    } else if (strcmp(kw, "reference") == 0 && iarg + 1 < narg) {
      Tref_ = LIGGGHTS_SINTER::parse_number(error, FIXNAME, arg[iarg + 1], "reference");
      if (!(Tref_ > 0.0 && Tref_ <= SinterLaw::MAX_TEMPERATURE_K)) {
        char msg[200];
        snprintf(msg, sizeof(msg), "fix sinter/temperature: reference temperature must be > 0 K and <= %g K, got %g K",
                 SinterLaw::MAX_TEMPERATURE_K, Tref_);
        error->all(FLERR, msg);
      }
      iarg += 2;
    } else {
      char msg[300];
      char *end = NULL;
      strtod(kw, &end);
      if (end != kw && *end == '\0' && expand_)
        snprintf(msg, sizeof(msg), "fix sinter/temperature: expansion takes exactly %d coefficients (one per atom type), "
                                   "found more ('%s')", ntypes, kw);
      else
        snprintf(msg, sizeof(msg), "fix sinter/temperature: unknown or incomplete keyword '%s'", kw);
      error->all(FLERR, msg);
    }
  }
  // cold and hot scales only with an activation temperature to tell cold from hot segments (A29, A65)
  const bool split = cold > 0.0 || hot > 0.0 || adapt_on_;
  map_.build(program_, base, cold > 0.0 ? cold : base, split ? lowest_activation_temperature() : 0.0, hot > 0.0 ? hot : base);
  if (adapt_on_) {
    const std::string bad = SinterLaw::check_adaptive_time_scale(adapt_, map_.largest_adaptive_scale());
    if (!bad.empty()) error->all(FLERR, (std::string(FIXNAME) + ": time_scale " + bad).c_str());
  }
  if (dt_real > 0.0) {            // the real-mass step; masses M times larger -> step sqrt(M) longer
    update->dt = dt_real * std::sqrt(mass_scale_ > 0.0 ? mass_scale_ : 1.0);
    update->timestep_set = true;
  }
  T_ = program_.value(process_time());
  t_last_ = process_time();

  if (expand_) {
    if (!atom->radius_flag || !atom->rmass_flag)
      error->all(FLERR, "fix sinter/temperature expansion needs atom_style sphere/granular (radius and rmass)");
    rad_mass_vary_flag = 1;     // radius, rmass, density forward-communicated; neighbour check sees growth
  }
}

// the per-atom reference radius lives in a fix property/atom: migrates with atoms, goes into restarts
void FixSinterTemperature::post_create()
{
  if (!expand_) return;
  std::string name = std::string("sinterRefRadius_") + id;
  rref_name_ = new char[name.size() + 1];
  strcpy(rref_name_, name.c_str());
  fix_rref_ = static_cast<FixPropertyAtom *>(modify->find_fix_property(rref_name_, "property/atom", "scalar", 0, 0, style, false));
  if (!fix_rref_) {
    const char *fixarg[9] = {rref_name_, "all", "property/atom", rref_name_, "scalar", "yes", "no", "no", "0."};
    fix_rref_ = modify->add_fix_property_atom(9, const_cast<char **>(fixarg), style);
  }
}

double FixSinterTemperature::positive(const char *s, const char *what)
{
  const double v = LIGGGHTS_SINTER::parse_number(error, FIXNAME, s, what);
  if (!(v > 0.0)) {
    char msg[200];
    snprintf(msg, sizeof(msg), "%s: %s must be > 0, got %g", FIXNAME, what, v);
    error->all(FLERR, msg);
  }
  return v;
}

// T_on: the lowest sinterActivationTemperature over all type pairs [K]
double FixSinterTemperature::lowest_activation_temperature() const
{
  Fix *f = modify->find_fix_property("sinterActivationTemperature", "property/global", "peratomtypepair", 0, 0, style, false);
  if (!f)
    error->all(FLERR, "fix sinter/temperature: time_scale ... cold/hot needs the activation temperatures (fix property/global "
                      "sinterActivationTemperature peratomtypepair ..., defined before this fix) to find T_on");
  FixPropertyGlobal *p = static_cast<FixPropertyGlobal *>(f);
  double T_on = p->compute_array(0, 0);
  for (int i = 0; i < p->size_array_rows; ++i)
    for (int j = 0; j < p->size_array_cols; ++j) T_on = std::min(T_on, p->compute_array(i, j));
  return T_on;
}

int FixSinterTemperature::setmask()
{
  return POST_INTEGRATE;
}

void FixSinterTemperature::init()
{
  clock_.continue_at(update->ntimestep, update->dt);
  if (expand_) {
    fix_rref_ = static_cast<FixPropertyAtom *>(modify->find_fix_property(rref_name_, "property/atom", "scalar", 0, 0, style));
  }
  apply_mass_scale();
}

// rmass = M rho_type 4/3 pi r_ref^3: absolute, so repeating it (every run, after a restart, on a
// data file with mass-scaled densities) changes nothing
void FixSinterTemperature::apply_mass_scale()
{
  if (mass_scale_ <= 0.0) return;
  if (!atom->radius_flag || !atom->rmass_flag)
    error->all(FLERR, "fix sinter/temperature mass_scale needs atom_style sphere/granular (radius and rmass)");
  const double *rref = fix_rref_ ? fix_rref_->vector_atom : NULL;
  double *radius = atom->radius, *rmass = atom->rmass, *density = atom->density;
  const int *type = atom->type, *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; ++i) {
    if (!(mask[i] & groupbit)) continue;
    const double r0 = (rref && rref[i] > 0.0) ? rref[i] : radius[i];
    density[i] = mass_scale_ * rho_[type[i]];                    // as the set command: rmass = 4/3 pi r^3 rho
    rmass[i] = 4.0 * M_PI / 3.0 * r0 * r0 * r0 * density[i];
    if (r0 != radius[i]) density[i] = rmass[i] / (4.0 * M_PI / 3.0 * radius[i] * radius[i] * radius[i]);
  }
}

// Stage of a step: the first stage whose last step (stage end rule) is not before it; from the
// clock now, so it holds between runs and for any dt. n_stages()+1 past the end.
int FixSinterTemperature::stage_of_step(long long step) const
{
  const int K = map_.n_stages();
  for (int k = 1; k <= K; ++k)
    if (SinterLaw::last_step_before(update->ntimestep, clock_.t, map_.stage_end(k), update->dt, k == K) >= step) return k;
  return K + 1;
}

double FixSinterTemperature::expansion_factor(int type, double T) const
{
  return 1.0 + alpha_[type] * (T - Tref_);
}

// Specimen T at the current process time: the furnace program, or with thermal_lag its exact
// first-order response over the process time since the last update (A51); the grain size over
// the same interval (A50). Radii r = r_ref (1 + alpha (T - Tref)), mass kept.
void FixSinterTemperature::apply_temperature()
{
  const double t = process_time(), dt = t - t_last_, T_old = T_;
  if (lag_time_ > 0.0) {
    if (dt > 0.0) T_ = SinterLaw::lagged_temperature(T_, program_.value(t_last_), program_.value(t), dt, lag_time_);
  } else {
    T_ = program_.value(t);
  }
  if (grain_on_ && dt > 0.0) G_ = SinterLaw::grow_grain(grain_, G_, T_old, T_, dt);
  t_last_ = t;
  if (!expand_) return;
  double *rref = fix_rref_->vector_atom;
  double *radius = atom->radius, *rmass = atom->rmass, *density = atom->density;
  const int *type = atom->type, *mask = atom->mask;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; ++i) {
    if (!(mask[i] & groupbit)) continue;
    if (rref[i] == 0.0) rref[i] = radius[i];          // new atom: its radius is taken at Tref
    radius[i] = rref[i] * expansion_factor(type[i], T_);
    density[i] = rmass[i] / (4.0 * M_PI / 3.0 * radius[i] * radius[i] * radius[i]);
  }
}

void FixSinterTemperature::setup(int)
{
  stage_ = stage_of_step(update->ntimestep + 1);   // the stage this run begins
  apply_temperature();
}

void FixSinterTemperature::post_integrate()
{
  clock_.advance(update->ntimestep, update->dt);
  if (adapt_on_ && update->ntimestep % SinterLaw::ADAPT_EVERY == 0) adapt_time_scale();
  stage_ = stage_of_step(update->ntimestep);
  apply_temperature();
}

// A70: every ADAPT_EVERY steps (whatever the runs) the specimen volume is sampled; in a cold or hot piece,
// with a full window, its scale follows the strain rate over the window. A rise keeps the
// stage's end at or after the end of the run in progress, so that `run` with f_ID[15] steps stays
// within the stage; it falls while the servo of a fix sinter/press on this clock lags.
void FixSinterTemperature::adapt_time_scale()
{
  const double t = process_time(), lnV = std::log(domain->xprd * domain->yprd * domain->zprd);
  if (n_samples_ == SinterLaw::ADAPT_WINDOW) {
    for (int k = 1; k < n_samples_; ++k) { samples_t_[k - 1] = samples_t_[k]; samples_lnV_[k - 1] = samples_lnV_[k]; }
    --n_samples_;
  }
  samples_t_[n_samples_] = t;
  samples_lnV_[n_samples_] = lnV;
  ++n_samples_;
  if (n_samples_ < SinterLaw::ADAPT_WINDOW || !map_.adaptive(clock_.t)) return;
  const double alpha_max = largest_expansion();
  const double rate = SinterLaw::specimen_strain_rate(lnV, samples_lnV_[0], t - samples_t_[0], alpha_max, program_.slope(t));
  const double scale = map_.scale(clock_.t);
  const double steps_to_run_end = static_cast<double>(update->laststep - update->ntimestep);
  // the stage then ends no earlier than one step after the run's last step: a stage that did not end
  // within the run at its start does not end within it (the next run's setup schedules the outputs
  // of the stage's end, e.g. in.cycle's stage-end snapshot)
  const double cap = (map_.piece_end_process_time(clock_.t) - t) / ((steps_to_run_end + 2.0) * update->dt);
  const bool servo_holds = servo_error_ <= adapt_.servo_band;   // the error after the last step
  const double next = SinterLaw::next_time_scale(adapt_, map_.hot(clock_.t), scale, rate, map_.built_scale(clock_.t), cap, servo_holds);
  if (next != scale) map_.rescale(clock_.t, next);
}

double FixSinterTemperature::compute_scalar()
{
  return T_;
}

double FixSinterTemperature::compute_vector(int n)
{
  switch (n) {
    case 0: return T_;
    case 1: return program_.segment(process_time());
    case 2: return clock_.t;
    case 3: return program_.slope(process_time());
    case 4: return T_ - KELVIN_OFFSET;
    case 5: return process_time();
    case 6: return std::min(stage_, map_.n_stages());   // after the program: its last stage goes on
    case 7:
    case 8: {
      // the stage of the next step and its last step: `run` to it completes the stage in progress
      const long long step = update->ntimestep;
      const int k = stage_of_step(step + 1), K = map_.n_stages();
      const long long last = k > K ? step : SinterLaw::last_step_before(step, clock_.t, map_.stage_end(k), update->dt, k == K);
      return static_cast<double>(n == 7 ? last : last - step);
    }
    case 14: {
      // the steps of the next run: the stage's rest, with adapt in chunks that end on multiples of
      // ADAPT_CHUNK steps (the scale rises only within a run that ends before its stage, A70)
      const long long step = update->ntimestep;
      const int k = stage_of_step(step + 1), K = map_.n_stages();
      if (k > K) return 0.0;
      const long long left = SinterLaw::last_step_before(step, clock_.t, map_.stage_end(k), update->dt, k == K) - step;
      if (!adapt_on_) return static_cast<double>(left);
      return static_cast<double>(std::min(left, SinterLaw::ADAPT_CHUNK - step % SinterLaw::ADAPT_CHUNK));
    }
    case 15: return std::min(stage_of_step(update->ntimestep + 1), map_.n_stages() + 1);
    case 16: return program_.end_time();
    case 17:
    case 18: {
      // steps the rest needs at the largest scales it may take (18: in the hot pieces alone), the
      // ETA's count without the densification's own strain, which the fix cannot know ahead (in.cycle)
      const double alpha_max = largest_expansion();
      const double left = map_.simulated_time_left(clock_.t, program_, adapt_on_, [&](bool hot, double built, double dTdt) {
        return SinterLaw::largest_time_scale(adapt_, hot, built, alpha_max, dTdt);
      }, n == 18);
      return left / update->dt;
    }
    case 9: return clock_.t / map_.end_time();
    case 10: return time_scale();
    case 12: return program_.value(process_time());
    case 13: return G_;
    default:   // the program's last step
      return static_cast<double>(SinterLaw::last_step_before(update->ntimestep, clock_.t, map_.end_time(), update->dt, true));
  }
}

double FixSinterTemperature::largest_expansion() const
{
  double alpha_max = 0.0;
  for (size_t k = 1; k < alpha_.size(); ++k) alpha_max = std::max(alpha_max, alpha_[k]);
  return alpha_max;
}

double FixSinterTemperature::largest_expansion_factor() const
{
  double f = 1.0;
  if (!expand_) return f;
  for (size_t t = 1; t < alpha_.size(); ++t) {
    const double hot = expansion_factor(t, program_.max_value()), cold = expansion_factor(t, program_.min_value());
    f = std::max(f, std::max(hot, cold));
  }
  return f;
}

// largest radius a particle of this type reaches over the whole program (neighbour cut-off)
double FixSinterTemperature::max_rad(int type)
{
  if (!expand_ || type < 1 || type >= static_cast<int>(alpha_.size())) return 0.0;
  const double *rref = fix_rref_ ? fix_rref_->vector_atom : NULL;
  double rmax = 0.0;
  for (int i = 0; i < atom->nlocal; ++i) {
    if (atom->type[i] != type || !(atom->mask[i] & groupbit)) continue;
    const double r0 = (rref && rref[i] > 0.0) ? rref[i] : atom->radius[i];
    if (r0 > rmax) rmax = r0;
  }
  double rmax_all = 0.0;
  MPI_Allreduce(&rmax, &rmax_all, 1, MPI_DOUBLE, MPI_MAX, world);
  const double f = expansion_factor(type, program_.max_value());
  const double fmin = expansion_factor(type, program_.min_value());
  return rmax_all * (f > fmin ? f : fmin);
}

// program time, then the specimen temperature and the grain size (thermal_lag, grain_growth)
// and the time map with the adaptive state (A70): the pieces, the volume samples
void FixSinterTemperature::write_restart(FILE *fp)
{
  std::vector<double> extra(restart_extra_size());
  extra[0] = T_;
  extra[1] = G_;
  extra[2] = map_.n_pieces();
  map_.pieces_to(&extra[3]);
  double *w = &extra[3 + SinterLaw::ProcessClock::PIECE_VALUES * map_.n_pieces()];
  w[0] = n_samples_;
  for (int k = 0; k < SinterLaw::ADAPT_WINDOW; ++k) { w[1 + k] = samples_t_[k]; w[1 + SinterLaw::ADAPT_WINDOW + k] = samples_lnV_[k]; }
  LIGGGHTS_SINTER::write_program_state(fp, comm->me, clock_, program_, &extra[0], static_cast<int>(extra.size()));
}

int FixSinterTemperature::restart_extra_size() const
{
  return 3 + SinterLaw::ProcessClock::PIECE_VALUES * map_.n_pieces() + 1 + 2 * SinterLaw::ADAPT_WINDOW;
}

void FixSinterTemperature::restart(char *buf)
{
  double head[3];   // T, G, the pieces of the time map; then the pieces and the samples
  LIGGGHTS_SINTER::read_program_state(error, FIXNAME, buf, clock_, program_, head, 3);
  if (grain_on_ && head[1] > 0.0) G_ = head[1];
  const double *list = reinterpret_cast<const double *>(buf);
  const bool same_map = static_cast<int>(list[1]) == program_.n_segments() && list[2] == program_.end_time() &&
                        static_cast<int>(head[2]) == map_.n_pieces();
  if (same_map) {
    const double *extra = list + LIGGGHTS_SINTER::PROGRAM_STATE_SIZE;
    SinterLaw::ProcessClock written = map_;
    written.pieces_from(&extra[3]);
    if (map_.has_scales_of(written, adapt_on_)) {
      if (adapt_on_) map_ = written;    // the run goes on with the time map as it was, exactly (A67, A70)
    } else {
      // other scales than the run that wrote it (or its map adapted and this fix does not adapt):
      // the saved state keeps its process time, the rest of the schedule runs at this fix's scales
      const double t_saved = written.process_time(clock_.t);
      map_.continue_from(clock_.t, t_saved);
      char msg[300];
      snprintf(msg, sizeof(msg), "fix sinter/temperature: the time scales differ from those of the run that wrote the "
                                 "restart file: going on from its process time %.6g s at this fix's scales", t_saved);
      error->warning(FLERR, msg);
    }
    if (adapt_on_) {                    // the volume samples of the last decisions
      const double *w = &extra[3 + SinterLaw::ProcessClock::PIECE_VALUES * map_.n_pieces()];
      n_samples_ = std::min(static_cast<int>(w[0]), static_cast<int>(SinterLaw::ADAPT_WINDOW));
      for (int k = 0; k < SinterLaw::ADAPT_WINDOW; ++k) { samples_t_[k] = w[1 + k]; samples_lnV_[k] = w[1 + SinterLaw::ADAPT_WINDOW + k]; }
    }
  }
  T_ = lag_time_ > 0.0 ? head[0] : program_.value(process_time());
  t_last_ = process_time();
  // f_ID[7] before the first run after read_restart: the stage the next run continues (a restart
  // written mid-stage resumes that stage, in.cycle's resume_step)
  stage_ = stage_of_step(update->ntimestep + 1);
}
