/* ----------------------------------------------------------------------
   liggghts-sinter: `pair_style gran model sinter tangential history`

   Thin LIGGGHTS adapter of the sintering contact law: the formulas are in
   sinter_law.h, the contact's states and transitions in sinter_contact.h,
   the per-pair constants in sinter_pair_constants.h / sinter_params.h. The
   contact history slots (names, order, meaning) come from the one table
   liggghts_sinter/data/contact_layout.json via the generated
   sinter_contact_layout.h; all are symmetric scalars (newton flag "0").
   Temperature, cooling and the diffusion speed-up of the time scaling come
   from fix sinter/temperature. Particle-wall contacts are compaction-type only.
------------------------------------------------------------------------- */

#ifdef NORMAL_MODEL
NORMAL_MODEL(SINTER,sinter,6)
#else
#ifndef NORMAL_MODEL_SINTER_H_
#define NORMAL_MODEL_SINTER_H_

#include "contact_models.h"
#include "normal_model_base.h"
#include "global_properties.h"
#include "modify.h"
#include "neighbor.h"
#include "update.h"
#include "atom.h"
#include "error.h"
#include "fix_sinter_temperature.h"
#include "contact_safety.h"
#include "input_bounds.h"
#include "sinter_contact.h"
#include "sinter_params.h"
#include <cmath>
#include <cstdio>

namespace LIGGGHTS {
namespace ContactModels {

class ContactModelBase;

template<>
class NormalModel<SINTER> : public NormalModelBase
{
public:
  // Bonds act up to this separation factor of r_i + r_j (history kept while in range, A12).
  static double bondRangeFactor() { return SinterLaw::BOND_RANGE_FACTOR; }

  NormalModel(LAMMPS *lmp, IContactHistorySetup *hsetup, class ContactModelBase *cmb) :
    NormalModelBase(lmp, hsetup, cmb),
    Yeff(NULL), Geff(NULL), betaeff(NULL), tangential_damping(true), hist_off(-1), fixT(NULL),
    pass_step(-1.0), previous_pass_step(-1.0)
  {
    for (int k = 0; k < SinterLaw::N_HISTORY; ++k) {
      const int off = hsetup->add_history_value(SinterLaw::HISTORY_NAMES[k], "0");
      if (k == 0) hist_off = off;
      else if (off != hist_off + k)      // sinter_contact.h addresses the slots from the first one
        error->all(FLERR, "pair gran model sinter: its contact history slots are not consecutive");
      if (cmb) cmb->add_history_offset(SinterLaw::HISTORY_NAMES[k], off);   // by name, for computes
    }
  }

  void registerSettings(Settings &settings)
  {
    settings.registerOnOff("tangential_damping", tangential_damping, true);
  }

  inline void postSettings(IContactHistorySetup *, ContactModelBase *) {}

  void connectToProperties(PropertyRegistry &registry)
  {
    registry.registerProperty("Yeff", &MODEL_PARAMS::createYeff, "model sinter");   // Eq. (2)
    registry.registerProperty("Geff", &MODEL_PARAMS::createGeff, "model sinter");
    registry.registerProperty("betaeff", &MODEL_PARAMS::createBetaEff, "model sinter");
    registry.connect("Yeff", Yeff, "model sinter");
    registry.connect("Geff", Geff, "model sinter");
    registry.connect("betaeff", betaeff, "model sinter");
    table.connect(registry, "model sinter");

    fixT = static_cast<LAMMPS_NS::FixSinterTemperature *>(modify->find_fix_style_strict("sinter/temperature", 0));
    if (!fixT)
      error->all(FLERR, "pair gran model sinter needs a fix sinter/temperature defined before the run "
                        "(it supplies the temperature T of Eq. 9-10)");
    neighbor->register_contact_dist_factor(bondRangeFactor());
    checkSkin();
  }

  // before the ghosts are built: a skin of many particle diameters (e.g. no `neighbor` command,
  // LIGGGHTS' SI default 1 mm) would replicate a periodic micrometre specimen millions of times
  void checkSkin()
  {
    double rmax = 0.0, all = 0.0;
    for (int i = 0; i < atom->nlocal; ++i) if (atom->radius[i] > rmax) rmax = atom->radius[i];
    MPI_Allreduce(&rmax, &all, 1, MPI_DOUBLE, MPI_MAX, world);
    if (all > 0.0 && neighbor->skin > SinterLaw::MAX_SKIN_DIAMETERS * 2.0 * all) {
      char msg[400];
      snprintf(msg, sizeof(msg), "pair gran model sinter: neighbor skin %g m is more than %g diameters of the largest "
               "particle (%g m); set it with 'neighbor SKIN bin' (e.g. a quarter of the smallest radius)",
               neighbor->skin, SinterLaw::MAX_SKIN_DIAMETERS, 2.0 * all);
      error->all(FLERR, msg);
    }
  }

  inline double stressStrainExponent() { return 1.5; }

  inline void beginPass(SurfacesIntersectData &sidata, ForceData &, ForceData &)
  {
    // the steps of this and of the previous advancing pass, for the separated-contact rule (A40); in a
    // new process the previous pass is the step before: restart files carry the histories of the step
    // they are written at (the write_restart command, and periodic ones with cmake/patches/0005)
    if (sidata.computeflag && sidata.shearupdate && static_cast<double>(update->ntimestep) != pass_step) {
      previous_pass_step = pass_step >= 0.0 ? pass_step : static_cast<double>(update->ntimestep) - 1.0;
      pass_step = static_cast<double>(update->ntimestep);
    }
    table.update_temperature(fixT->temperature(), fixT->cooling(), fixT->time_scale() * fixT->mobility_factor());
  }

  inline void endPass(SurfacesIntersectData &, ForceData &, ForceData &) {}

  inline void surfacesIntersect(SurfacesIntersectData &sidata, ForceData &i_forces, ForceData &j_forces)
  {
    using namespace SinterLaw;
    if (sidata.contact_flags) *sidata.contact_flags |= CONTACT_NORMAL_MODEL;
    const int it = sidata.itype, jt = sidata.jtype;
    ContactGeometry g;
    g.reff = sidata.is_wall ? sidata.radi : effective_radius(sidata.radi, sidata.radj);
    g.rmin = sidata.is_wall ? sidata.radi : min_radius(sidata.radi, sidata.radj);
    g.u = sidata.deltan;
    g.E = Yeff[it][jt];

    double Fel, kn, contact_a = hertz_contact_radius(g.reff, g.u);
    bool damped = true;
    if (sidata.is_wall || !sidata.contact_history) {     // walls: compaction only
      Fel = compaction_force(g, kn);
    } else {
      double *h = &sidata.contact_history[hist_off];
      const PairConstants &p = table.pair(it, jt);
      if (sidata.computeflag && sidata.shearupdate)
        advance_contact(h, pair_code(it, jt), p, table.rates(it, jt), fixT->cooling(), g, update->dt,
                        static_cast<double>(update->ntimestep), previous_pass_step);
      Fel = contact_force(h, p, g, kn);
      if (h[HIST_NECK] > contact_a) contact_a = h[HIST_NECK];
      damped = contact_is_damped(h);
    }

    // Eq. (1) damping c_n v_rn in compaction and bond states (A4); tangential stiffness (A5)
    const double St = tangential_stiffness(Geff[it][jt], contact_a);
    const double gamman = damped ? damping_coefficient(betaeff[it][jt], contact_stiffness(g.E, contact_a), sidata.meff) : 0.0;
    const double Fn = Fel - gamman * sidata.vn;
    if (!contact_is_safe(Fn, kn, sidata.meff, update->dt))
      unsafe_contact(sidata.i, sidata.j, sidata.is_wall, it, jt, Fn, kn, sidata.meff, g.u,
                     sidata.is_wall || !sidata.contact_history ? NULL : &sidata.contact_history[hist_off]);

    sidata.Fn = Fn;
    sidata.kn = kn;
    sidata.kt = St;
    sidata.gamman = gamman;
    sidata.gammat = tangential_damping ? damping_coefficient(betaeff[it][jt], St, sidata.meff) : 0.0;

    const double F = sidata.is_wall ? Fn * sidata.area_ratio : Fn;
    for (int d = 0; d < 3; ++d) i_forces.delta_F[d] += F * sidata.en[d];
    if (!sidata.is_wall)
      for (int d = 0; d < 3; ++d) j_forces.delta_F[d] -= F * sidata.en[d];
  }

  // Separated but within bondRangeFactor: sintered necks and bonds still pull (tension).
  inline void surfacesClose(SurfacesCloseData &scdata, ForceData &i_forces, ForceData &j_forces)
  {
    using namespace SinterLaw;
    if (scdata.is_wall || !scdata.contact_history) return;
    double *h = &scdata.contact_history[hist_off];
    if (contact_state(h) == COMPACTION) return;   // never sintered: no cohesion, history dropped
    if (scdata.contact_flags) *scdata.contact_flags |= CONTACT_NORMAL_MODEL;

    const int i = scdata.i, j = scdata.j, it = scdata.itype, jt = scdata.jtype;
    const double r = std::sqrt(scdata.rsq);
    const double en[3] = {scdata.delta[0] / r, scdata.delta[1] / r, scdata.delta[2] / r};
    const double vn = (scdata.v_i[0] - scdata.v_j[0]) * en[0] + (scdata.v_i[1] - scdata.v_j[1]) * en[1] +
                      (scdata.v_i[2] - scdata.v_j[2]) * en[2];
    ContactGeometry g;
    g.reff = effective_radius(scdata.radi, scdata.radj);
    g.rmin = min_radius(scdata.radi, scdata.radj);
    g.u = scdata.radsum - r;                                 // < 0 here
    g.E = Yeff[it][jt];
    const PairConstants &p = table.pair(it, jt);
    if (scdata.computeflag && scdata.shearupdate)
      advance_contact(h, pair_code(it, jt), p, table.rates(it, jt), fixT->cooling(), g, update->dt,
                      static_cast<double>(update->ntimestep), previous_pass_step);
    double kn;
    const double Fel = contact_force(h, p, g, kn);

    const double mi = atom->rmass ? atom->rmass[i] : atom->mass[it];
    const double mj = atom->rmass ? atom->rmass[j] : atom->mass[jt];
    const double meff = mi * mj / (mi + mj);
    const double gamman = contact_is_damped(h) ?
        damping_coefficient(betaeff[it][jt], contact_stiffness(g.E, h[HIST_NECK]), meff) : 0.0;
    const double Fn = Fel - gamman * vn;
    if (!contact_is_safe(Fn, kn, meff, update->dt)) unsafe_contact(i, j, false, it, jt, Fn, kn, meff, g.u, h);
    for (int d = 0; d < 3; ++d) {
      i_forces.delta_F[d] += Fn * en[d];
      j_forces.delta_F[d] -= Fn * en[d];
    }
    scdata.has_force_update = true;
  }

private:
  // A non-finite force or a time step beyond the contact's stability limit (A41), seen on this rank:
  // one ERROR line naming the contact, then the whole run stops (MPI_Abort ends every rank).
  __attribute__((noinline, cold)) void unsafe_contact(int i, int j, bool is_wall, int it, int jt, double Fn, double kn,
                                                       double meff, double u, const double *h)
  {
    using namespace SinterLaw;
    const int state = h ? contact_state(h) : COMPACTION;
    char who[160], what[300];
    if (is_wall)
      snprintf(who, sizeof(who), "particle %d (type %d) and wall type %d", atom->tag[i], it, jt);
    else
      snprintf(who, sizeof(who), "particles %d (type %d) and %d (type %d)", atom->tag[i], it, atom->tag[j], jt);
    if (!std::isfinite(Fn))
      snprintf(what, sizeof(what), "the normal force is %g N (overlap u = %g m, neck a = %g m, viscous overlap u_v = %g m)",
               Fn, u, h ? h[HIST_NECK] : 0.0, h ? h[HIST_VISCOUS_OVERLAP] : 0.0);
    else
      snprintf(what, sizeof(what), "the time step %g s exceeds its stability limit %g s (k_n = %g N/m, m_eff = %g kg, "
               "A41): reduce the timestep or raise mass_scale", update->dt, critical_time_step(kn, meff), kn, meff);
    char msg[700];
    snprintf(msg, sizeof(msg), "ERROR: pair gran model sinter: contact of %s, state %s, at step " BIGINT_FORMAT
             ", stage %d: %s\n", who, state >= 0 && state < N_STATES ? STATE_LABELS[state] : "unknown",
             update->ntimestep, fixT->stage(), what);
    if (screen) { fputs(msg, screen); fflush(screen); }
    if (logfile) { fputs(msg, logfile); fflush(logfile); }
    MPI_Abort(world, 1);
  }

  double **Yeff, **Geff, **betaeff;
  bool tangential_damping;
  int hist_off;                           // offset of the first sinter slot (HIST_STATE)
  SinterParams::Table table;
  LAMMPS_NS::FixSinterTemperature *fixT;
  double pass_step, previous_pass_step;  // steps of the last two advancing passes (pass_step -1: none yet), A40
};

} // namespace ContactModels
} // namespace LIGGGHTS

#endif
#endif
