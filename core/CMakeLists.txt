# core: kinematics, IK optimisers, synergy models, tasks, the controller and the distance. Eigen only.
synergy_library(core
  SOURCES
    chain.cpp
    kinematics.cpp
    ik_optimiser.cpp
    synergy_model.cpp
    tabulated_model.cpp
    task.cpp
    options.cpp
    speed_profile.cpp
    motion.cpp
    distance.cpp
    controller.cpp
  PUBLIC_LIBS Eigen3::Eigen)
