/* ----------------------------------------------------------------------
   liggghts-sinter: LIGGGHTS side of the per-type-pair constants of the
   sintering law (sinter_pair_constants.h): reads
   `fix property/global NAME peratomtypepair N v11 ... vNN` (SI units) through
   the property registry, raises one ERROR line naming the constant and the
   type pair for a value out of range, and keeps the folded constants and the
   temperature-dependent rates per pair for the contact loop.
------------------------------------------------------------------------- */

#ifndef LIGGGHTS_SINTER_PARAMS_H
#define LIGGGHTS_SINTER_PARAMS_H

#include "global_properties.h"
#include "property_registry.h"
#include "error.h"
#include "sinter_pair_constants.h"
#include <string>
#include <vector>

namespace LIGGGHTS {
namespace SinterParams {

// Creator functions (the registry wants one function pointer per property name).
template<int K>
inline MatrixProperty *createConstant(PropertyRegistry &registry, const char *caller, bool)
{
  return MODEL_PARAMS::createPerTypePairProperty(registry, SinterLaw::CONSTANTS[K].name, caller);
}

class Table {
public:
  Table() : ntypes_(0), T_(-1.0), cooling_(false), speedup_(-1.0) {}

  void connect(PropertyRegistry &registry, const char *caller)
  {
    using namespace SinterLaw;
    static const MatrixPropertyCreator creators[N_CONSTANTS] = {
      &createConstant<0>, &createConstant<1>, &createConstant<2>, &createConstant<3>, &createConstant<4>,
      &createConstant<5>, &createConstant<6>, &createConstant<7>, &createConstant<8>};
    double **m[N_CONSTANTS];
    for (int k = 0; k < N_CONSTANTS; ++k) {
      registry.registerProperty(CONSTANTS[k].name, creators[k]);
      m[k] = NULL;
      registry.connect(CONSTANTS[k].name, m[k], caller);
    }
    LAMMPS_NS::LAMMPS *lmp = registry.getLAMMPS();
    ntypes_ = registry.max_type();
    pairs_.assign((ntypes_ + 1) * (ntypes_ + 1), PairConstants());
    rates_.assign((ntypes_ + 1) * (ntypes_ + 1), PairRates());
    for (int i = 1; i <= ntypes_; ++i)
      for (int j = 1; j <= ntypes_; ++j) {
        double values[N_CONSTANTS];
        for (int k = 0; k < N_CONSTANTS; ++k) {
          values[k] = m[k][i][j];
          const std::string msg = check_constant(k, i, j, values[k]);
          if (!msg.empty()) lmp->error->all(FLERR, msg.c_str());
        }
        pairs_[index(i, j)] = fold_constants(values);
      }
    T_ = -1.0;
  }

  // Eq. (8)-(10) factors for all pairs at temperature T (cheap: ntypes^2 exp()); speedup: the
  // diffusion speed-up of the time scaling (process seconds per simulated second)
  void update_temperature(double T, bool cooling, double speedup)
  {
    if (T == T_ && cooling == cooling_ && speedup == speedup_) return;
    T_ = T;
    cooling_ = cooling;
    speedup_ = speedup;
    for (int i = 1; i <= ntypes_; ++i)
      for (int j = 1; j <= ntypes_; ++j) rates_[index(i, j)] = SinterLaw::pair_rates(pairs_[index(i, j)], T, cooling, speedup);
  }

  const SinterLaw::PairConstants &pair(int i, int j) const { return pairs_[index(i, j)]; }
  const SinterLaw::PairRates &rates(int i, int j) const { return rates_[index(i, j)]; }

private:
  int index(int i, int j) const { return i * (ntypes_ + 1) + j; }

  int ntypes_;
  double T_;
  bool cooling_;
  double speedup_;
  std::vector<SinterLaw::PairConstants> pairs_;
  std::vector<SinterLaw::PairRates> rates_;
};

} // namespace SinterParams
} // namespace LIGGGHTS

#endif
