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
#include "sinter_contact.h"
#include "sinter_params.h"
#include <cmath>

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
    Yeff(NULL), Geff(NULL), betaeff(NULL), tangential_damping(true), hist_off(-1), fixT(NULL)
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
  }

  inline double stressStrainExponent() { return 1.5; }

  inline void beginPass(SurfacesIntersectData &, ForceData &, ForceData &)
  {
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
        advance_contact(h, pair_code(it, jt), p, table.rates(it, jt), fixT->cooling(), g, update->dt);
      Fel = contact_force(h, p, g, kn);
      if (h[HIST_NECK] > contact_a) contact_a = h[HIST_NECK];
      damped = contact_is_damped(h);
    }

    // Eq. (1) damping c_n v_rn in compaction and bond states (A4); tangential stiffness (A5)
    const double St = tangential_stiffness(Geff[it][jt], contact_a);
    const double gamman = damped ? damping_coefficient(betaeff[it][jt], contact_stiffness(g.E, contact_a), sidata.meff) : 0.0;
    const double Fn = Fel - gamman * sidata.vn;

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
      advance_contact(h, pair_code(it, jt), p, table.rates(it, jt), fixT->cooling(), g, update->dt);
    double kn;
    const double Fel = contact_force(h, p, g, kn);

    const double mi = atom->rmass ? atom->rmass[i] : atom->mass[it];
    const double mj = atom->rmass ? atom->rmass[j] : atom->mass[jt];
    const double gamman = contact_is_damped(h) ?
        damping_coefficient(betaeff[it][jt], contact_stiffness(g.E, h[HIST_NECK]), mi * mj / (mi + mj)) : 0.0;
    const double Fn = Fel - gamman * vn;
    for (int d = 0; d < 3; ++d) {
      i_forces.delta_F[d] += Fn * en[d];
      j_forces.delta_F[d] -= Fn * en[d];
    }
    scdata.has_force_update = true;
  }

private:
  double **Yeff, **Geff, **betaeff;
  bool tangential_damping;
  int hist_off;                           // offset of the first sinter slot (HIST_STATE)
  SinterParams::Table table;
  LAMMPS_NS::FixSinterTemperature *fixT;
};

} // namespace ContactModels
} // namespace LIGGGHTS

#endif
#endif
