// The batched kernel built for the instruction set "generic" (2 lanes); see core/batch_kernel.inl.
#define SYNERGY_BATCH_NS generic
#define SYNERGY_BATCH_LANES 2
#include "batch_kernel.inl"

namespace synergy::batch_detail {
void run_generic(const Setup& s, const double* lane_params, double* out) { generic::run(s, lane_params, out); }
}  // namespace synergy::batch_detail
