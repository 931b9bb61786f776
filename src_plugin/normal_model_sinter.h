/* ----------------------------------------------------------------------
   liggghts-sinter: `pair_style gran model sinter tangential history`

   LIGGGHTS adapter of the sintering contact law (sinter_law.h, Eq. 1-14 of
   Nosewicz et al. 2019). Per contact it keeps, as contact history:
     sinter_state  COMPACTION (Kelvin-Voigt Hertz, Eq. 1-3),
                   SINTERING (Maxwell element + driving force, Eq. 4-13),
                   BOND (cohesive elastic bond with damping, Sec. 2.3, after
                   a >= a_max of Eq. 14 or when cooling starts)
     sinter_neck   neck radius a [m] (COMPACTION: Eq. 12's a0 from the overlap)
     sinter_uv     SINTERING: viscous overlap u_v; BOND: rest overlap u_ref [m]
     sinter_pair   100*min(type)+max(type), so contact dumps name the pair
     sinter_u_prev overlap u at the last update [m] (neck growth, Eq. 13)
   All are symmetric scalars (newton flag "0"). Temperature comes from
   fix sinter/temperature. Particle-wall contacts are compaction-type only.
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
#include "sinter_law.h"
#include "sinter_params.h"
#include <cmath>

namespace LIGGGHTS {
namespace ContactModels {

class ContactModelBase;

template<>
class NormalModel<SINTER> : public NormalModelBase
{
public:
  // Bonds act up to this separation factor of r_i + r_j (history kept while in range).
  static double bondRangeFactor() { return 1.02; }

  NormalModel(LAMMPS *lmp, IContactHistorySetup *hsetup, class ContactModelBase *cmb) :
    NormalModelBase(lmp, hsetup, cmb),
    Yeff(NULL), Geff(NULL), betaeff(NULL), tangential_damping(true), fixT(NULL)
  {
    state_off = hsetup->add_history_value("sinter_state", "0");
    neck_off  = hsetup->add_history_value("sinter_neck", "0");
    uv_off    = hsetup->add_history_value("sinter_uv", "0");
    pair_off  = hsetup->add_history_value("sinter_pair", "0");
    uprev_off = hsetup->add_history_value("sinter_u_prev", "0");
    if (cmb) {                        // by name, for compute sinter/contacts
      cmb->add_history_offset("sinter_state", state_off);
      cmb->add_history_offset("sinter_neck", neck_off);
      cmb->add_history_offset("sinter_uv", uv_off);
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
    table.update_temperature(fixT->temperature(), fixT->cooling(), fixT->time_scale());
  }

  inline void endPass(SurfacesIntersectData &, ForceData &, ForceData &) {}

  inline void surfacesIntersect(SurfacesIntersectData &sidata, ForceData &i_forces, ForceData &j_forces)
  {
    if (sidata.contact_flags) *sidata.contact_flags |= CONTACT_NORMAL_MODEL;
    const int it = sidata.itype, jt = sidata.jtype;
    const double reff = sidata.is_wall ? sidata.radi : SinterLaw::effective_radius(sidata.radi, sidata.radj);
    const double rmin = sidata.is_wall ? sidata.radi : SinterLaw::min_radius(sidata.radi, sidata.radj);
    const double u = sidata.deltan;
    const double E = Yeff[it][jt];
    const double hertz_a = std::sqrt(reff * u);          // Hertz contact radius

    double Fel, kn, contact_a;
    bool damped = true;
    if (sidata.is_wall || !sidata.contact_history) {     // walls: compaction only
      kn = 2.0 * E * hertz_a;
      Fel = 4.0 / 3.0 * E * hertz_a * u;                 // Eq. (1), elastic part
      contact_a = hertz_a;
    } else {
      double *hist = sidata.contact_history;
      if (sidata.computeflag && sidata.shearupdate)
        advance(hist, it, jt, reff, rmin, u, E);
      Fel = normalElasticForce(hist, it, jt, reff, u, hertz_a, E, kn);
      contact_a = hist[neck_off] > hertz_a ? hist[neck_off] : hertz_a;
      damped = hist[state_off] != SinterLaw::SINTERING;  // Eq. (6): the Maxwell dashpot is the dissipation
    }

    // Eq. (1) damping c_n v_rn in compaction and bond states (declared assumption A4)
    const double sqrtFiveOverSix = 0.91287092917527685576161630466800355658790782499663875;
    const double Sn = 2.0 * E * contact_a;
    const double St = 8.0 * Geff[it][jt] * contact_a;
    const double gamman = damped ? -2.0 * sqrtFiveOverSix * betaeff[it][jt] * std::sqrt(Sn * sidata.meff) : 0.0;
    const double Fn = Fel - gamman * sidata.vn;

    sidata.Fn = Fn;
    sidata.kn = kn;
    sidata.kt = St;
    sidata.gamman = gamman;
    sidata.gammat = tangential_damping ? -2.0 * sqrtFiveOverSix * betaeff[it][jt] * std::sqrt(St * sidata.meff) : 0.0;

    const double F = sidata.is_wall ? Fn * sidata.area_ratio : Fn;
    i_forces.delta_F[0] += F * sidata.en[0];
    i_forces.delta_F[1] += F * sidata.en[1];
    i_forces.delta_F[2] += F * sidata.en[2];
    if (!sidata.is_wall) {
      j_forces.delta_F[0] -= F * sidata.en[0];
      j_forces.delta_F[1] -= F * sidata.en[1];
      j_forces.delta_F[2] -= F * sidata.en[2];
    }
  }

  // Separated but within bondRangeFactor: sintered necks and bonds still pull (tension).
  inline void surfacesClose(SurfacesCloseData &scdata, ForceData &i_forces, ForceData &j_forces)
  {
    if (scdata.is_wall || !scdata.contact_history) return;
    double *hist = scdata.contact_history;
    if (hist[state_off] == SinterLaw::COMPACTION) return;   // never sintered: no cohesion, history dropped
    if (scdata.contact_flags) *scdata.contact_flags |= CONTACT_NORMAL_MODEL;

    const int i = scdata.i, j = scdata.j, it = scdata.itype, jt = scdata.jtype;
    const double r = std::sqrt(scdata.rsq);
    const double en[3] = {scdata.delta[0] / r, scdata.delta[1] / r, scdata.delta[2] / r};
    const double vn = (scdata.v_i[0] - scdata.v_j[0]) * en[0] + (scdata.v_i[1] - scdata.v_j[1]) * en[1] +
                      (scdata.v_i[2] - scdata.v_j[2]) * en[2];
    const double u = scdata.radsum - r;                      // < 0 here
    const double reff = SinterLaw::effective_radius(scdata.radi, scdata.radj);
    const double rmin = SinterLaw::min_radius(scdata.radi, scdata.radj);
    const double E = Yeff[it][jt];
    if (scdata.computeflag && scdata.shearupdate)
      advance(hist, it, jt, reff, rmin, u, E);
    double kn;
    const double Fel = normalElasticForce(hist, it, jt, reff, u, 0.0, E, kn);

    const double mi = atom->rmass ? atom->rmass[i] : atom->mass[it];
    const double mj = atom->rmass ? atom->rmass[j] : atom->mass[jt];
    const double sqrtFiveOverSix = 0.91287092917527685576161630466800355658790782499663875;
    const double gamman = hist[state_off] == SinterLaw::SINTERING ? 0.0 :
                          -2.0 * sqrtFiveOverSix * betaeff[it][jt] * std::sqrt(2.0 * E * hist[neck_off] * mi * mj / (mi + mj));
    const double Fn = Fel - gamman * vn;
    for (int d = 0; d < 3; ++d) {
      i_forces.delta_F[d] += Fn * en[d];
      j_forces.delta_F[d] -= Fn * en[d];
    }
    scdata.has_force_update = true;
  }

private:
  // State transitions and the time integration of the neck and the viscous overlap (one step).
  inline void advance(double *hist, int it, int jt, double reff, double rmin, double u, double E)
  {
    using namespace SinterLaw;
    if (hist[pair_off] == 0.0) hist[pair_off] = it < jt ? 100 * it + jt : 100 * jt + it;   // new contact
    const SinterParams::PairRates &pr = table.rates(it, jt);
    int state = static_cast<int>(hist[state_off]);
    if (state == BOND) return;                            // nothing evolves
    if (state == COMPACTION && !pr.sintering) {           // neck it would start with, Eq. (12), for the dumps
      hist[neck_off] = initial_neck(rmin, u);
      return;
    }
    const SinterParams::PairConstants &pc = table.pair(it, jt);
    const double dt = update->dt;
    const double a_floor = pc.neck_floor * rmin;
    const double a_max = rmin * pc.sin_half_psi;                     // Eq. (14)
    if (state == COMPACTION) {                            // starts sintering; Eq. (12): initial neck
      const double a0 = initial_neck(rmin, u);
      hist[neck_off] = a0 > a_floor ? a0 : a_floor;
      hist[uv_off] = 0.0;                                 // spring takes all the overlap at first
      hist[uprev_off] = u;
      hist[state_off] = state = SINTERING;
    }
    if (state != SINTERING) return;

    const double K = hertz_prefactor(E, reff);
    if (pr.sintering) {
      const double a = grow_neck(hist[neck_off], rmin, u - hist[uprev_off], a_floor);  // Eq. (13)
      hist[neck_off] = a;
      hist[uprev_off] = u;
      const double eta = a * a * a * a / pr.mobility;                          // Eq. (8)
      const double ue = maxwell_elastic_overlap(K, eta, dt, u, hist[uv_off]);  // Eq. (4)-(7)
      hist[uv_off] = u - ue;
      if (a < a_max) return;
    } else if (!fixT->cooling()) {
      hist[uprev_off] = u;            // below T_act while not cooling: dashpot frozen, spring elastic,
      return;                         // neck fixed
    }
    // Switch to the bond (a >= a_max, Eq. 14, or cooling): keep the net normal force continuous;
    // the bond's rest overlap is where that force would vanish.
    const double a = hist[neck_off];
    const double Fnet = hertz_force(K, u - hist[uv_off]) - driving(pc, reff, a);
    hist[uv_off] = u - Fnet / bond_stiffness(E, a);
    hist[state_off] = BOND;
  }

  // Elastic + driving part of the normal force for the stored state (no history change).
  // hertz_a = sqrt(reff u) (0 when separated)
  inline double normalElasticForce(const double *hist, int it, int jt, double reff, double u, double hertz_a,
                                   double E, double &kn) const
  {
    using namespace SinterLaw;
    const int state = static_cast<int>(hist[state_off]);
    if (state == COMPACTION) {                       // Eq. (1): 4/3 E sqrt(r) u^3/2 = 4/3 E sqrt(r u) u
      kn = 2.0 * E * hertz_a;
      return 4.0 / 3.0 * E * hertz_a * u;
    }
    if (state == BOND) {
      kn = bond_stiffness(E, hist[neck_off]);
      return kn * (u - hist[uv_off]);
    }
    const double K = hertz_prefactor(E, reff);      // SINTERING
    const double ue = u - hist[uv_off];
    const double sqrt_ue = std::sqrt(std::fabs(ue));
    kn = 1.5 * K * sqrt_ue;
    return K * ue * sqrt_ue - driving(table.pair(it, jt), reff, hist[neck_off]);        // Eq. (6), A11
  }

  // Eq. (11) with the per-pair on/off factor folded into drive_coeff = pi gamma_s (0 or 1)
  static inline double driving(const SinterParams::PairConstants &pc, double reff, double a)
  {
    return pc.drive_coeff * (4.0 * reff * pc.one_minus_cos_half_psi + a * pc.sin_half_psi);
  }

  double **Yeff, **Geff, **betaeff;
  bool tangential_damping;
  int state_off, neck_off, uv_off, pair_off, uprev_off;
  SinterParams::Table table;
  LAMMPS_NS::FixSinterTemperature *fixT;
};

} // namespace ContactModels
} // namespace LIGGGHTS

#endif
#endif
