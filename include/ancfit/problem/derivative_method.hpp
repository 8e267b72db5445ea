// How the forward model's derivatives with respect to the parameters are
// taken ([solver] jacobian): exact (implicit differentiation of the
// equilibrium, docs/calibration.md) or central differences.
#pragma once

namespace ancfit {

enum class DerivativeMethod { Exact, Central };

}  // namespace ancfit
