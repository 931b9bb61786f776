/* ----------------------------------------------------------------------
   liggghts-sinter: the life of one sintering contact — one function per state
   (compaction, sintering, bond) and one per transition — on its history slots
   h[HIST_*] (sinter_contact_layout.h, generated from the one table
   liggghts_sinter/data/contact_layout.json). Plain C++, no LIGGGHTS types;
   the formulas are those of sinter_law.h. The adapter normal_model_sinter.h
   passes a pointer to the contact's first slot.

     COMPACTION --(T >= T_act, not cooling: start_sintering)--> SINTERING
     SINTERING  --(a >= a_max, Eq. 14, or cooling, A13: form_bond)--> BOND
------------------------------------------------------------------------- */

#ifndef LIGGGHTS_SINTER_CONTACT_H
#define LIGGGHTS_SINTER_CONTACT_H

#include "sinter_contact_layout.h"
#include "sinter_law.h"
#include "sinter_pair_constants.h"

namespace SinterLaw {

// What a contact needs to know about its two spheres and the step.
struct ContactGeometry {
  double reff;   // Eq. (3)
  double rmin;   // Eq. (12)-(14)
  double u;      // overlap, > 0 when interpenetrating
  double E;      // Eq. (2)
};

inline int contact_state(const double *h) { return static_cast<int>(h[HIST_STATE]); }

// --- COMPACTION: Kelvin-Voigt Hertz, Eq. (1)-(3) ----------------------------------------------

// the neck the contact would start sintering with, Eq. (12), kept for the dumps and the census
inline void compaction_step(double *h, const ContactGeometry &g) { h[HIST_NECK] = initial_neck(g.rmin, g.u); }

inline double compaction_force(const ContactGeometry &g, double &kn)
{
  if (g.u <= 0.0) { kn = 0.0; return 0.0; }
  const double a_h = hertz_contact_radius(g.reff, g.u);
  kn = contact_stiffness(g.E, a_h);
  return hertz_force_folded(g.E, a_h, g.u);
}

// --- COMPACTION -> SINTERING: Eq. (12) neck (floored, A1), the spring takes all the overlap ------

inline void start_sintering(double *h, const PairConstants &p, const ContactGeometry &g)
{
  const double a0 = initial_neck(g.rmin, g.u), a_floor = p.neck_floor * g.rmin;
  h[HIST_NECK] = a0 > a_floor ? a0 : a_floor;
  h[HIST_VISCOUS_OVERLAP] = 0.0;
  h[HIST_OVERLAP_PREV] = g.u;
  h[HIST_STATE] = SINTERING;
}

// --- SINTERING: Maxwell element + driving force, Eq. (4)-(13) ---------------------------------

// One step at T >= T_act: neck growth (Eq. 13), then the Maxwell element (Eq. 4-8).
inline void sintering_step(double *h, const PairConstants &p, const PairRates &r, const ContactGeometry &g, double dt)
{
  const double u_prev = h[HIST_OVERLAP_PREV], uv_old = h[HIST_VISCOUS_OVERLAP];
  const double a = grow_neck(h[HIST_NECK], g.rmin, g.u - u_prev, p.neck_floor * g.rmin);
  h[HIST_NECK] = a;
  h[HIST_OVERLAP_PREV] = g.u;
  // c = dt K / eta with eta = a^4 / mobility (Eq. 8); the last step's u_e as the Newton guess
  const double a2 = a * a;
  const double c = dt * hertz_prefactor(g.E, g.reff) * r.mobility / (a2 * a2);
  const double ue = maxwell_elastic_overlap_c(c, g.u, uv_old, u_prev - uv_old);
  h[HIST_VISCOUS_OVERLAP] = g.u - ue;
}

// Below T_act while not cooling (a contact that sintered, then T fell back): dashpot frozen,
// spring elastic, neck fixed; the overlap is tracked so the neck grows from here on (Eq. 13).
inline void sintering_pause(double *h, const ContactGeometry &g) { h[HIST_OVERLAP_PREV] = g.u; }

// Eq. (6) with the Hertz spring (A11 in tension) minus the driving force (Eq. 11)
inline double sintering_force(const double *h, const PairConstants &p, const ContactGeometry &g, double &kn)
{
  const double K = hertz_prefactor(g.E, g.reff);
  const double ue = g.u - h[HIST_VISCOUS_OVERLAP];
  kn = hertz_stiffness(K, ue);
  return hertz_force(K, ue) - pair_driving_force(p, g.reff, h[HIST_NECK]);
}

// --- SINTERING -> BOND: keep the net normal force continuous (A12) -----------------------------

// The rest overlap is kept as a fraction of the pair's effective radius, so a bond expands and
// contracts with its particles (A12): stored in absolute length it would pull the pair together by
// the radii's thermal contraction in cooling.
inline void form_bond(double *h, const PairConstants &p, const ContactGeometry &g)
{
  double kn;
  const double F = sintering_force(h, p, g, kn);
  h[HIST_BOND_REST_OVERLAP] = bond_rest_overlap(bond_stiffness(g.E, h[HIST_NECK]), g.u, F) / g.reff;
  h[HIST_STATE] = BOND;
}

// --- BOND: linear elastic about the rest overlap, tension allowed (Sec. 2.3, A12) --------------

inline double bond_rest_overlap_now(const double *h, const ContactGeometry &g) { return h[HIST_BOND_REST_OVERLAP] * g.reff; }

inline double bonded_force(const double *h, const ContactGeometry &g, double &kn)
{
  kn = bond_stiffness(g.E, h[HIST_NECK]);
  return bond_force(kn, g.u, bond_rest_overlap_now(h, g));
}

// --- one step of the contact's life, and its force ---------------------------------------------

// A sintering contact's step: sinter (Eq. 13, 4-8) and bond at a_max (Eq. 14), bond on cooling
// (A13), or pause below T_act.
inline void sinter_or_bond(double *h, const PairConstants &p, const PairRates &r, bool cooling,
                           const ContactGeometry &g, double dt)
{
  if (r.sintering) {
    sintering_step(h, p, r, g, dt);
    if (h[HIST_NECK] >= p.sin_half_psi * g.rmin) form_bond(h, p, g);     // a_max, Eq. (14)
  } else if (cooling) {
    form_bond(h, p, g);
  } else {
    sintering_pause(h, g);
  }
}

// A sintering or bonded contact whose last update was before the previous advancing step was
// beyond the bond range in between (LIGGGHTS keeps its history until the next neighbour rebuild):
// it starts again as a new contact, so a separated neck cannot revive (A40). previous_step < 0:
// no previous step is known (the adapter knows one in every pass, A40; the kernel API may not), nothing is reset.
inline bool separated_since_last_step(const double *h, double previous_step)
{
  return previous_step >= 0.0 && contact_state(h) != COMPACTION && h[HIST_LAST_STEP] < previous_step;
}

inline void reset_contact(double *h)
{
  for (int k = 0; k < N_HISTORY; ++k) h[k] = 0.0;
}

// One step of the contact's life at time step `step`; previous_step: the step every contact still
// within the bond range was last advanced at (default: the step before; < 0: unknown). cooling:
// the temperature program is in a cooling segment (A13); pair: type pair code.
inline void advance_contact(double *h, int pair, const PairConstants &p, const PairRates &r, bool cooling,
                            const ContactGeometry &g, double dt, double step, double previous_step)
{
  if (separated_since_last_step(h, previous_step)) reset_contact(h);
  h[HIST_LAST_STEP] = step;
  if (h[HIST_PAIR] == 0.0) h[HIST_PAIR] = pair;        // a new contact
  switch (contact_state(h)) {
    case COMPACTION:
      if (!r.sintering) { compaction_step(h, g); return; }
      start_sintering(h, p, g);                        // and it sinters from this step on
      sinter_or_bond(h, p, r, cooling, g, dt);
      return;
    case SINTERING:
      sinter_or_bond(h, p, r, cooling, g, dt);
      return;
    default:                                           // BOND: nothing evolves
      return;
  }
}

// ... in a run whose every step advances every contact in range (the previous step is step - 1)
inline void advance_contact(double *h, int pair, const PairConstants &p, const PairRates &r, bool cooling,
                            const ContactGeometry &g, double dt, double step)
{
  advance_contact(h, pair, p, r, cooling, g, dt, step, step - 1.0);
}

// elastic + driving part of the normal force of the stored state (repulsive > 0); kn = dF/du
inline double contact_force(const double *h, const PairConstants &p, const ContactGeometry &g, double &kn)
{
  switch (contact_state(h)) {
    case COMPACTION: return compaction_force(g, kn);
    case SINTERING: return sintering_force(h, p, g, kn);
    default: return bonded_force(h, g, kn);
  }
}

// The Maxwell dashpot is the sintering state's dissipation (Eq. 6); the others get c_n (A4).
inline bool contact_is_damped(const double *h) { return contact_state(h) != SINTERING; }

// Elastic energy stored in the contact's spring (census, quasi-static check)
inline double contact_elastic_energy(const double *h, const ContactGeometry &g)
{
  switch (contact_state(h)) {
    case COMPACTION: return g.u > 0.0 ? hertz_energy(hertz_prefactor(g.E, g.reff), g.u) : 0.0;
    case SINTERING: return hertz_energy(hertz_prefactor(g.E, g.reff), g.u - h[HIST_VISCOUS_OVERLAP]);
    default: return bond_energy(bond_stiffness(g.E, h[HIST_NECK]), g.u - bond_rest_overlap_now(h, g));
  }
}

// Neck a of the contact for statistics: compaction contacts Eq. (12) from the current overlap
inline double contact_neck(const double *h, const ContactGeometry &g)
{
  return contact_state(h) == COMPACTION ? initial_neck(g.rmin, g.u) : h[HIST_NECK];
}

}  // namespace SinterLaw

#endif
