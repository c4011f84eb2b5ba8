# core: kinematics, IK optimisers, synergy models, controller and distance. Needs only Eigen.
add_library(core
  chain.cpp
  kinematics.cpp
  ik_optimiser.cpp
  synergy_model.cpp
  motion.cpp
  distance.cpp
  controller.cpp)
add_library(synergy::core ALIAS core)
target_include_directories(core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(core PUBLIC Eigen3::Eigen)
synergy_target_warnings(core)
