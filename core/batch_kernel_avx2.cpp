// The batched kernel built for the instruction set "avx2" (4 lanes); see core/batch_kernel.inl.
#define SYNERGY_BATCH_NS avx2
#define SYNERGY_BATCH_LANES 4
#include "batch_kernel.inl"

namespace synergy::batch_detail {
void run_avx2(const Setup& s, const double* lane_params, double* out) { avx2::run(s, lane_params, out); }
}  // namespace synergy::batch_detail
