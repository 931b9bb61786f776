/* ----------------------------------------------------------------------
   liggghts-sinter: fix sinter/press

   fix ID all sinter/press [clock TEMPFIX] [units si|process] start p0 SEGMENT ... rate_max E
                                   [gain g] [integral Ti] [pressure_scale P] [lateral rigid|open|free]
                                   [die_friction beta]
   fix ID all sinter/press [clock TEMPFIX] [units si|process] file PATH ...
     SEGMENT = ramp p rate R | ramp p time t | hold t | hold stage K
       units si (default): Pa, Pa/s, s;  units process: MPa, MPa/min, min
     clock TEMPFIX: the program is in the process time of fix sinter/temperature TEMPFIX (one
       time map for both, A28); `hold stage K` holds until stage K of its schedule begins.
       Without clock the program time is the simulated time.

   Uniaxial hot press in a box periodic in x, y and z: the x and y lengths are
   the die (declared assumption A8), and the z length is servo-controlled so
   that the axial stress sigma_zz measured from the contact virial follows the
   pressure program p(t) (the punch). The die (lateral, also by
   fix_modify ID lateral ...): rigid = x, y fixed; open (default) = fixed
   while the lateral stress is compressive, released when it would be
   tensile (the specimen parts from the die wall; a die cannot pull);
   free = x, y servoed to zero stress (the ejected, free-standing specimen).
   Atoms are remapped affinely with the box (as fix deform remap x).
   die_friction beta (A52, die_friction.h): the specimen is a sample of a die-pressed part whose
   axial stress decays from the punch by wall friction (Janssen); the servo then holds the mean
   p_eff = p (1 - exp(-beta)) / beta, beta = 4 mu_w K H / D (default off, beta = 0: p_eff = p).
   Control law (every step, after the forces), e = (p(t) - sigma_zz) / (gain * P):
     eps_dot = -rate_max * clamp(tanh(e) + I, -1, 1),
     dI/dt = e / Ti while |e| < 0.05 or e I < 0 (unwinding, A66), I in [-1, 1]  (only with 'integral Ti')
     P = pressure_scale (default: the program's largest pressure),
   i.e. it compresses when the measured stress is below the target. rate_max
   [1/s] is required (it depends on the time/mass scaling); gain defaults to 0.1.
   The integral term (PI control) supplies the steady strain rate of a
   densifying (sintering) specimen, which a proportional servo can only
   follow with a pressure deficit; without it I = 0.
   Tuning: the loop time constant gain*P/(M*rate_max) (M: constrained modulus
   of the packing) must be long against the elastic wave transit time
   L_z/sqrt(M/rho_bulk), else the servo rings; a real-mass 20 um NiAl-Al2O3
   specimen holds 30 MPa within 0.01 % with rate_max 3e4, gain 0.1 (tests).
   Output: f_ID[1..11] = target p [Pa] (p_eff with die_friction), measured sigma_zz [Pa], z length [m],
   strain rate [1/s], segment (1-based), program time [s] (process time with clock), integral term I,
   sigma_xx, sigma_yy [Pa] (compression positive), x and y lengths [m].
   The program time, I and the die (lateral) are written to restart files.
   ERROR when a particle touches two periodic images of another one (checked
   on reneighbouring steps): the specimen is too small for its largest
   particles at the density reached (LIGGGHTS keeps one contact history per
   partner id). ERROR at the start of the first run when the specimen could
   get there: pressed to rho_max (fix_modify ID rho_max R, default 1.02; 0:
   the present box) its shortest length is not above 2 f E (r1 + r2)
   (periodic_image_rule.h, A25).
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
FixStyle(sinter/press,FixSinterPress)
#else

#ifndef LMP_FIX_SINTER_PRESS_H
#define LMP_FIX_SINTER_PRESS_H

#include "fix.h"
#include "piecewise_program.h"
#include "periodic_image_rule.h"

namespace LAMMPS_NS {

class FixSinterPress : public Fix {
public:
  FixSinterPress(class LAMMPS *, int, char **);
  ~FixSinterPress();
  int setmask();
  void init();
  void setup(int);
  void post_integrate();
  void end_of_step();
  void pre_exchange();
  double compute_vector(int);
  void write_restart(FILE *);
  void restart(char *);
  int modify_param(int, char **);

private:
  void report_to_clock();
  enum { LATERAL_RIGID, LATERAL_OPEN, LATERAL_FREE };
  void measure_stresses();
  int parse_lateral(const char *);
  double program_time() const;
  class FixSinterTemperature *find_clock();
  void check_specimen_size();

  SinterLaw::PiecewiseLinearProgram program_;
  SinterLaw::ProgramClock clock_;   // program time [s]
  double rate_max_, gain_, pscale_, integral_time_, integral_;
  class Pair *pair_;               // for the periodic-image check
  int lateral_;                    // die walls x, y: LATERAL_*
  double stress_[3];               // measured xx, yy, zz [Pa], compression positive
  double p_target_, p_measured_, strain_rate_;
  double rate_[3];                 // box strain rates x, y, z decided at the end of the last step
  double pfactor_;                  // die_friction: mean pressure / punch pressure (Janssen, A52)
  char *id_temp_, *id_press_;
  class Compute *pressure_;
  char *id_clock_;                 // fix sinter/temperature whose process time the program follows (or NULL)
  class FixSinterTemperature *clock_fix_;
  double rho_max_ = LIGGGHTS_SINTER::RHO_MAX;   // densest rho_rel for the start-of-run check (A25)
  bool size_checked_ = false;
};

}

#endif
#endif
