#include <synergy/cluster/mpi_sweep.hpp>

#include <cstdlib>
#include <string>

namespace synergy::cluster {

bool launched_with_several_ranks(int* ranks) {
  // OpenMPI's mpirun, PMI (MPICH, Slurm's srun --mpi=pmi2), PMIx (srun --mpi=pmix), a Slurm step.
  for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE", "SLURM_STEP_NUM_TASKS"}) {
    const char* v = std::getenv(var);
    if (!v) continue;
    char* end = nullptr;
    const long n = std::strtol(v, &end, 10);
    if (end != v && n > 1) {
      if (ranks) *ranks = static_cast<int>(n);
      return true;
    }
  }
  return false;
}

}  // namespace synergy::cluster
