/* ----------------------------------------------------------------------
   liggghts-sinter: fix sinter/temperature

   fix ID group sinter/temperature [units si|process] start T0 SEGMENT ... [KEYWORD ...]
   fix ID group sinter/temperature [units si|process] file PATH [KEYWORD ...]
     SEGMENT = ramp T_end rate R | ramp T_end time t | hold t
       units si (default): K, K/s, s;  units process: degC, K/min (= degC/min), min
     PATH    = text file of "time_s T_K" (si) or "time_min T_C" (process) lines, # comments,
               time 0 first
   KEYWORD = expansion a1 .. aN | reference Tref
           | time_scale S [cold Sc] [hot Sh] [adapt RATE SMAX] | mass_scale M density rho1 .. rhoN | timestep DT
           | thermal_lag TAU | grain_growth n k0 Q G0 m

   Prescribes the uniform temperature T(t) (piecewise_program.h; syntax: program_args.h), which the
   sinter contact model reads every step, and, with `expansion`, scales every
   particle radius as r = r_ref (1 + alpha_type (T - Tref)) keeping its mass
   (density adjusted). r_ref is stored per atom (restart-safe); radii in the
   data file are taken to be at Tref (default 293.15 K).
   The program is in process time t. time_scale S (A28, A29, A65): simulated time = t / S, t / Sc
   in heating ramps at or below T_on (the lowest sinterActivationTemperature over the type
   pairs) and in cooling ramps, t / Sh where contacts sinter (heating above T_on, holds at or
   above T_on; default Sh = S) (SinterLaw::ProcessClock); the contact model multiplies its
   mobility by the current scale (time_scale()), so diffusion runs S times faster.
   adapt RATE SMAX [cold_max SMAXc] [servo_band B] (A70, adaptive_time_scale.h): in every piece the scale follows
   the specimen's strain rate (but the holds below T_on after the hot pieces: the unloading keeps S),
   S = RATE / max(|d ln V/dt|, 3 alpha_max |dT/dt|) between the piece's
   S, Sc or Sh and SMAX where contacts sinter, SMAXc elsewhere (V the box), so
   that the strain rate in simulated time stays near RATE [1/s]; it is decided every 125 steps
   over the last 1000; it falls while a fix sinter/press on this clock lags its pressure
   (|p - p_target| / (gain P) after the last step above B, default 0.05), and rises only while the run in progress ends before its stage: run the
   stages in runs of f_ID[15] steps (chunks of 10000), as in.cycle does. In restarts. RATE 0: off.
   mass_scale M density rho1 .. rhoN (A30): rmass = M rho_type 4/3 pi r_ref^3, set at every run's
   init (idempotent, so restarts and mass-scaled data files are not scaled twice).
   timestep DT: the real-mass time step; the run's step is DT sqrt(M).
   thermal_lag TAU [s of process time] (A51, thermal_lag.h): the specimen temperature (T, the
   expansion, the law) follows the program as dT/dt = (T_program - T)/TAU; stages and cooling
   stay on the program. grain_growth n k0 Q G0 m (A50, grain_growth.h; SI: -, m^n/s, J/mol, m, -):
   G^n - G0^n = k0 int exp(-Q/RT) dt over the specimen temperature in process time; the law's
   mobility is multiplied by (G0/G)^m (mobility_factor()). Both off by default; both in restarts.
   Output: f_ID = T [K]; f_ID[1..17] =
     [1] T [K]  [2] segment (1-based)  [3] simulated program time [s]
     [4] dT/dt [K/s of process time]  [5] T [degC]  [6] process time [s]
     [7] stage of the step in progress (at a run's start: the stage it begins)
     [8] last step of the stage in progress, that of the next step (stage end rule: the last step
         strictly before the stage's end in simulated time; the final stage's end step included)
     [9] steps left to [8] (what `run` needs to complete the stage; valid between runs)
     [10] fraction of the program done  [11] time scale [process s per simulated s]
     [12] last step of the whole program (at the scales of now)  [13] programmed (furnace) T [K]
     [14] grain size [m] (0 without grain_growth)  [15] steps of the next run: [9], with adapt at
     most to the next multiple of 10000 steps  [16] stage of the next step (n_stages + 1 after the
     program): a stage runs while [16] is its number  [17] process time of the program's end [s]
   Stage = segment of the schedule as written. State (program time) is written to restart files.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
FixStyle(sinter/temperature,FixSinterTemperature)
#else

#ifndef LMP_FIX_SINTER_TEMPERATURE_H
#define LMP_FIX_SINTER_TEMPERATURE_H

#include "fix.h"
#include "adaptive_time_scale.h"
#include "grain_growth.h"
#include "piecewise_program.h"
#include <vector>

namespace LAMMPS_NS {

class FixSinterTemperature : public Fix {
public:
  FixSinterTemperature(class LAMMPS *, int, char **);
  int setmask();
  void post_create();
  void init();
  void setup(int);
  void post_integrate();
  double compute_scalar();
  double compute_vector(int);
  void write_restart(FILE *);
  void restart(char *);
  double max_rad(int);
  // The fix holds per-type data (expansion) for types 1..ntypes: LIGGGHTS' material check then
  // accepts a specimen of only type 2 (a pure Al2O3 powder with the composite's type numbering).
  int min_type() { return 1; }

  // read by the sinter contact model
  double temperature() const { return T_; }
  int stage() const { return stage_; }          // stage of the step in progress (messages)
  bool cooling() const { return program_.slope(process_time()) < 0.0; }
  // process seconds per simulated second now: the factor of the diffusion mobility
  double time_scale() const { return map_.scale(clock_.t); }
  // factor of the neck mobility from grain growth (A50); exactly 1 without grain_growth
  double mobility_factor() const { return grain_on_ ? SinterLaw::grain_mobility_factor(grain_, G_) : 1.0; }
  double expansion_coefficient(int type) const { return alpha_[type]; }
  // largest radius factor r / r_ref that any type reaches over the program (>= 1; A15)
  double largest_expansion_factor() const;
  // largest expansion coefficient of the types [1/K] (0 without expansion)
  double largest_expansion() const;
  double reference_temperature() const { return Tref_; }
  // a fix sinter/press on this clock: its servo's error |p - p_target| / (gain P) after the last
  // step (and at setup); the adaptive scale falls while it exceeds servo_band (A70)
  void servo_error(double e) { servo_error_ = e; }

private:
  void apply_temperature();
  void apply_mass_scale();
  double positive(const char *s, const char *what);
  double expansion_factor(int type, double T) const;
  double process_time() const { return map_.process_time(clock_.t); }
  int stage_of_step(long long step) const;
  double lowest_activation_temperature() const;
  void adapt_time_scale();
  int restart_extra_size() const;

public:
  // the schedule in process time (a fix sinter/press following this clock holds to its stages)
  const SinterLaw::PiecewiseLinearProgram &schedule() const { return program_; }
  double current_process_time() const { return process_time(); }

private:
  SinterLaw::PiecewiseLinearProgram program_;   // in process time [s]
  SinterLaw::ProgramClock clock_;   // simulated program time [s]
  SinterLaw::ProcessClock map_;     // simulated -> process time
  int stage_;                       // stage of the step in progress (output)
  double mass_scale_;               // 0: masses left alone
  std::vector<double> rho_;         // true density per type [kg/m^3], with mass_scale
  double T_;                   // temperature at the program time [K]
  double Tref_;                // reference temperature of the radii [K]
  std::vector<double> alpha_;  // per type, index 1..ntypes
  double lag_time_;            // thermal_lag tau [s], 0 = off (A51)
  bool grain_on_;              // grain_growth (A50)
  SinterLaw::GrainGrowth grain_;
  double G_;                   // grain size [m]
  double t_last_;              // process time of the last temperature update [s]
  bool adapt_on_;              // time_scale ... adapt (A70)
  SinterLaw::AdaptiveTimeScale adapt_;
  double servo_error_;         // reported by a fix sinter/press (0 without one)
  int n_samples_;              // volume samples in the window, oldest first
  double samples_t_[SinterLaw::ADAPT_WINDOW], samples_lnV_[SinterLaw::ADAPT_WINDOW];
  bool expand_;
  class FixPropertyAtom *fix_rref_;
  char *rref_name_;
};

}

#endif
#endif
