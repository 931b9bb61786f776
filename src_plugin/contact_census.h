/* ----------------------------------------------------------------------
   liggghts-sinter: geometry and tallies of the contact census
   (compute sinter/contacts), free of LIGGGHTS types so they can be tested
   and reused on their own.
------------------------------------------------------------------------- */

#ifndef LIGGGHTS_SINTER_CONTACT_CENSUS_H
#define LIGGGHTS_SINTER_CONTACT_CENSUS_H

#include <cmath>

namespace SinterCensus {

// Volume of the lens shared by two spheres of radii r1, r2 whose centres are d apart
// (0 when they do not overlap; the smaller sphere's volume when one contains the other).
inline double lens_volume(double r1, double r2, double d)
{
  if (d >= r1 + r2) return 0.0;
  const double rs = r1 < r2 ? r1 : r2;
  if (d <= std::fabs(r1 - r2)) return 4.0 / 3.0 * M_PI * rs * rs * rs;
  const double h = r1 + r2 - d;
  return M_PI * h * h * (d * d + 2.0 * d * (r1 + r2) - 3.0 * (r1 - r2) * (r1 - r2)) / (12.0 * d);
}

// Row of the ordered type pair (ti <= tj), types 1..ntypes: 11, 12, .., 1N, 22, .., NN
inline int pair_row(int ti, int tj, int ntypes)
{
  if (ti > tj) { const int t = ti; ti = tj; tj = t; }
  return (ti - 1) * ntypes - (ti - 1) * (ti - 2) / 2 + (tj - ti);
}

inline int pair_rows(int ntypes) { return ntypes * (ntypes + 1) / 2; }

// Columns of one row of the census
enum Column { CONTACTS = 0, SINTERING, BONDS, NECK_SUM, LENS_VOLUME, ELASTIC_ENERGY, NCOLUMNS };

}  // namespace SinterCensus

#endif
