/* ----------------------------------------------------------------------
   liggghts-sinter: upper bounds of process inputs. A value beyond one is a
   typing error (a unit mix-up), not a process: the fixes refuse it with one
   ERROR line. Listed with their reasons in docs/inputs.md (checked against
   this file by tests/test_bad_input.py).
------------------------------------------------------------------------- */

#ifndef LIGGGHTS_SINTER_INPUT_BOUNDS_H
#define LIGGGHTS_SINTER_INPUT_BOUNDS_H

namespace SinterLaw {

// [K] temperatures of programs, references and activation: above every melting point (W 3695 K)
const double MAX_TEMPERATURE_K = 5000.0;
// [Pa] pressures of fix sinter/press: 10 GPa, beyond any die (hot pressing and HIP <= ~0.3 GPa)
const double MAX_PRESSURE_PA = 1e10;
// [-] neighbour skin in largest particle diameters: LIGGGHTS' SI default skin (1 mm) around
// micrometre particles makes every rank build millions of periodic ghost images (a hang, GBs)
const double MAX_SKIN_DIAMETERS = 5.0;

}  // namespace SinterLaw

#endif
