/* ----------------------------------------------------------------------
   liggghts-sinter: fix sinter/temperature

   fix ID group sinter/temperature start T0 SEGMENT ... [expansion a1 .. aN] [reference Tref]
   fix ID group sinter/temperature file PATH [expansion a1 .. aN] [reference Tref]
     SEGMENT = ramp T_end rate R | ramp T_end time t | hold t      (K, K/s, s)
     PATH    = text file of "time_s temperature_K" lines (# comments), time 0 first

   Prescribes the uniform temperature T(t) (piecewise_program.h; syntax: program_args.h), which the
   sinter contact model reads every step, and, with `expansion`, scales every
   particle radius as r = r_ref (1 + alpha_type (T - Tref)) keeping its mass
   (density adjusted). r_ref is stored per atom (restart-safe); radii in the
   data file are taken to be at Tref (default 293.15 K).
   Output: f_ID = T [K]; f_ID[1..5] = T [K], segment (1-based), program time [s],
   dT/dt [K/s], T [degC]. State (program time) is written to restart files.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
FixStyle(sinter/temperature,FixSinterTemperature)
#else

#ifndef LMP_FIX_SINTER_TEMPERATURE_H
#define LMP_FIX_SINTER_TEMPERATURE_H

#include "fix.h"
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
  bool cooling() const { return program_.slope(clock_.t) < 0.0; }
  double expansion_coefficient(int type) const { return alpha_[type]; }
  double reference_temperature() const { return Tref_; }

private:
  void apply_temperature();
  double expansion_factor(int type, double T) const;

  SinterLaw::PiecewiseLinearProgram program_;
  SinterLaw::ProgramClock clock_;   // program time [s]
  double T_;                   // temperature at the program time [K]
  double Tref_;                // reference temperature of the radii [K]
  std::vector<double> alpha_;  // per type, index 1..ntypes
  bool expand_;
  class FixPropertyAtom *fix_rref_;
  char *rref_name_;
};

}

#endif
#endif
