/* ----------------------------------------------------------------------
   liggghts-sinter: is a periodic box large enough for its two largest
   particles once it is pressed? (declared assumption A25)

   Along an axis of length L a particle a touches two periodic images of b
   when L < 2 f (r_a + r_b); LIGGGHTS keeps one contact history per partner
   id, so both contacts would share one neck (A21). A specimen is safe when
   in its densest state every length exceeds 2 f E (r_1 + r_2):
     x, y (the die, A8): their present lengths (the open die follows at most
       the thermal contraction in cooling, which E covers),
     z (the punch): min(L_z, V_solid / (L_x L_y rho_max)),
     f = bond range (contact_distance_factor), E = largest radial thermal
     expansion over the temperature program, r_1, r_2 = the two largest radii.
   Plain functions, no LIGGGHTS types; the Python twin is
   postproc/src/liggghts_sinter/box_safety.py (periodic_image_check,
   image_message), checked against this one in tests/test_reduced_specimen.py.
------------------------------------------------------------------------- */

#ifndef LIGGGHTS_SINTER_PERIODIC_IMAGE_RULE_H
#define LIGGGHTS_SINTER_PERIODIC_IMAGE_RULE_H

#include <cstdio>
#include <string>

namespace LIGGGHTS_SINTER {

const double RHO_MAX = 1.02;        // densest rho_rel of a hot-press cycle (runs end at 0.996-0.999)

struct ImageCheck {
  double lengths[3];   // box lengths at rho_max [m]
  double shortest;     // the shortest of them [m]
  int axis;            // 0, 1, 2 = x, y, z (the first of equal lengths)
  double required;     // 2 f E (r1 + r2) [m]
  bool safe;           // shortest > required
  double rho_max, bond_range, expansion;
};

inline ImageCheck periodic_image_check(double lx, double ly, double lz, double solid_volume, double r1,
                                       double r2, double rho_max, double bond_range, double expansion)
{
  ImageCheck c;
  const double pressed = rho_max > 0.0 ? solid_volume / (lx * ly * rho_max) : lz;
  c.lengths[0] = lx;
  c.lengths[1] = ly;
  c.lengths[2] = pressed < lz ? pressed : lz;
  c.axis = 0;
  for (int k = 1; k < 3; ++k)
    if (c.lengths[k] < c.lengths[c.axis]) c.axis = k;
  c.shortest = c.lengths[c.axis];
  c.required = 2.0 * bond_range * expansion * (r1 + r2);
  c.safe = c.shortest > c.required;
  c.rho_max = rho_max;
  c.bond_range = bond_range;
  c.expansion = expansion;
  return c;
}

// the refusal text, character for character the Python twin's
inline std::string image_message(const ImageCheck &c, long id_a, long id_b, double r_a, double r_b)
{
  char msg[600];
  snprintf(msg, sizeof(msg),
           "particles %ld and %ld (r %.4g and %.4g um) can touch two periodic images of each other: at "
           "relative density %.4g the box is %.4g x %.4g x %.4g um, and its shortest length %.4g um (%c) "
           "is not above 2 x %.4g (bond range) x %.4g (thermal expansion) x (r_a + r_b) = %.4g um",
           id_a, id_b, r_a * 1e6, r_b * 1e6, c.rho_max, c.lengths[0] * 1e6, c.lengths[1] * 1e6,
           c.lengths[2] * 1e6, c.shortest * 1e6, "xyz"[c.axis], c.bond_range, c.expansion, c.required * 1e6);
  return std::string(msg);
}

}

#endif
