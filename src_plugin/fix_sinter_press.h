/* ----------------------------------------------------------------------
   liggghts-sinter: fix sinter/press

   fix ID all sinter/press start p0 SEGMENT ... rate_max E [gain g] [pressure_scale P]
   fix ID all sinter/press file PATH ...
     SEGMENT = ramp p rate R | ramp p time t | hold t                  (Pa, Pa/s, s)

   Uniaxial hot press in a box periodic in x, y and z: x and y are held fixed
   (a rigid die: zero lateral strain, declared assumption A8), and the z
   length is servo-controlled so that the axial stress sigma_zz measured from
   the contact virial follows the pressure program p(t) (the punch).
   Atoms are remapped affinely with the box (as fix deform remap x).
   Control law (every step, after the forces):
     eps_dot = -rate_max * tanh((p(t) - sigma_zz) / (gain * P)),
     P = pressure_scale (default: the program's largest pressure),
   i.e. it compresses when the measured stress is below the target. rate_max
   [1/s] is required (it depends on the time/mass scaling); gain defaults to 0.1.
   Tuning: the loop time constant gain*P/(M*rate_max) (M: constrained modulus
   of the packing) must be long against the elastic wave transit time
   L_z/sqrt(M/rho_bulk), else the servo rings; a real-mass 20 um NiAl-Al2O3
   specimen holds 30 MPa within 0.01 % with rate_max 3e4, gain 0.1 (tests).
   Output: f_ID[1..6] = target p [Pa], measured sigma_zz [Pa], z length [m],
   strain rate [1/s], segment (1-based), program time [s].
   The program time is written to restart files.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
FixStyle(sinter/press,FixSinterPress)
#else

#ifndef LMP_FIX_SINTER_PRESS_H
#define LMP_FIX_SINTER_PRESS_H

#include "fix.h"
#include "piecewise_program.h"

namespace LAMMPS_NS {

class FixSinterPress : public Fix {
public:
  FixSinterPress(class LAMMPS *, int, char **);
  ~FixSinterPress();
  int setmask();
  void init();
  void setup(int);
  void end_of_step();
  double compute_vector(int);
  void write_restart(FILE *);
  void restart(char *);

private:
  double measured_stress();

  SinterLaw::PiecewiseLinearProgram program_;
  SinterLaw::ProgramClock clock_;   // program time [s]
  double rate_max_, gain_, pscale_;
  double p_target_, p_measured_, strain_rate_;
  char *id_temp_, *id_press_;
  class Compute *pressure_;
};

}

#endif
#endif
