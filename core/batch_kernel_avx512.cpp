// The batched kernel built for the instruction set "avx512" (8 lanes); see core/batch_kernel.inl.
#define SYNERGY_BATCH_NS avx512
#define SYNERGY_BATCH_LANES 8
#include "batch_kernel.inl"

namespace synergy::batch_detail {
void run_avx512(const Setup& s, const double* lane_params, double* out) { avx512::run(s, lane_params, out); }
}  // namespace synergy::batch_detail
