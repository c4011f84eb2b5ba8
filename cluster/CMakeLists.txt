# cluster: studies over MPI ranks (docs/cluster.md). Optional: without an MPI library the layer
# holds only the launcher check, and `synergy sweep --mpi` says how to enable MPI.
set(sources launch.cpp)
if(SYNERGY_HAVE_MPI)
  list(APPEND sources mpi_sweep.cpp)
endif()
synergy_library(cluster
  SOURCES ${sources}
  PUBLIC_LIBS study)
if(SYNERGY_HAVE_MPI)
  target_link_libraries(cluster PRIVATE MPI::MPI_C)
  # The C API only: OpenMPI's and MPICH's mpi.h would otherwise pull in the removed C++ bindings.
  target_compile_definitions(cluster PRIVATE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
  target_compile_definitions(cluster PUBLIC SYNERGY_HAVE_MPI=1)
endif()
