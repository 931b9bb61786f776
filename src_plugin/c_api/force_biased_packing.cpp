/* ----------------------------------------------------------------------
   liggghts-sinter: C ABI of the force-biased packer (packing/force_biased_packing.h) for Python
   (ctypes, liggghts_sinter.specimen.force_biased). Part of build/lib/libsinter_kernel.so.
------------------------------------------------------------------------- */

#include "packing/force_biased_packing.h"
#include <cstring>
#include <string>
#include <vector>

using namespace SinterPacking;

extern "C" {

// Packs n spheres: x n x 3 (in/out, median radii), r n (median 1), L 3; settings: max_iterations,
// tolerance, contraction, force_tolerance; progress may be null. state out: s_out, s_in, jammed
// (0/1), iterations, stages, neighbour builds. Returns 0, or 1 with the message.
int sinter_packing_force_biased(int n, double *x, const double *r, const double *L, double s_out_start,
                                long max_iterations, double tolerance, double contraction, double force_tolerance,
                                StageCallback progress, double *state_out, char *message, int message_len)
{
  const size_t count = n > 0 ? static_cast<size_t>(n) : 0;   // force_biased_packing refuses fewer than 2
  std::vector<double> xs(x, x + 3 * count), rs(r, r + count);
  const PackingSettings settings{max_iterations, tolerance, contraction, force_tolerance};
  PackingState state;
  const std::string e = force_biased_packing(xs, rs, L, s_out_start, settings, state, progress);
  if (!e.empty()) {
    if (message && message_len > 0) {
      strncpy(message, e.c_str(), message_len - 1);
      message[message_len - 1] = '\0';
    }
    return 1;
  }
  std::copy(xs.begin(), xs.end(), x);
  const double out[6] = {state.s_out, state.s_in, state.jammed ? 1.0 : 0.0, static_cast<double>(state.iterations),
                         static_cast<double>(state.stages), static_cast<double>(state.builds)};
  std::copy(out, out + 6, state_out);
  return 0;
}

}  // extern "C"
