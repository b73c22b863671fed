#pragma once
// Discretization of a continuous linear model, shared by all blocks that expose one.
#include <pntfuse/export.hpp>
#include <pntfuse/types.hpp>

namespace pntfuse {

// Φ = e^{F Δt}, Qd = ∫₀^Δt e^{F s} Qc e^{Fᵀ s} ds (Van Loan 1978), per noise term when
// split_noise is set (Qd_terms in the order of model.noise, Σ == Qd), written into `out`.
PNTFUSE_SDK_API void discretize(const ContinuousModel& model, double dt_s, bool split_noise,
                                DiscreteDynamics& out);

}  // namespace pntfuse
