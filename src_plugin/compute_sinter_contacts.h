/* ----------------------------------------------------------------------
   liggghts-sinter: compute sinter/contacts

   compute ID group sinter/contacts

   Census of the particle-particle contacts of pair_style gran model sinter,
   per type pair, for thermo output (Sec. 3.4, Fig. 12-15 of Nosewicz et al.
   2019). A contact is an overlapping pair (r < r_i + r_j), or a sintering
   neck or bond still within the bond range (contact_distance_factor).
   Both atoms must be in the group; a pair shared by two ranks counts once.
   Global array, one row per type pair (1-1, 1-2, .., 1-N, 2-2, .., N-N):
     c_ID[row][1] contacts           [2] in the sintering state
          [3] bonds (equilibrium, a >= a_max or cooled)
          [4] mean a/r_min (compaction contacts: a of Eq. 12 from the overlap)
          [5] summed lens volume of the overlaps [m^3]
          [6] elastic energy of the contacts' springs [J] (Hertz spring of
              compaction and sintering states, linear bond spring), for
              the quasi-static check kinetic / elastic energy
   Global vector, the same six columns over all type pairs (c_ID[1..6]; [4] is the mean a/r_min
   of all contacts).
------------------------------------------------------------------------- */

#ifdef COMPUTE_CLASS
ComputeStyle(sinter/contacts,ComputeSinterContacts)
#else

#ifndef LMP_COMPUTE_SINTER_CONTACTS_H
#define LMP_COMPUTE_SINTER_CONTACTS_H

#include "compute.h"

namespace LAMMPS_NS {

class ComputeSinterContacts : public Compute {
public:
  ComputeSinterContacts(class LAMMPS *, int &iarg, int, char **);
  ~ComputeSinterContacts();
  void init();
  void compute_array();
  void compute_vector();

private:
  class PairGran *pair_;
  int hist_off_;                  // offset of the first sinter history slot
  double **Yeff_;          // E* per type pair (LIGGGHTS' Yeff, Eq. 2)
  double *flat_local_, *flat_;
};

}

#endif
#endif
