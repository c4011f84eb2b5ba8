// Builds an Orocos KDL chain equal to a synergy Chain, the independent reference for FK and
// Jacobians in tests and benchmarks. Each synergy joint becomes a fixed segment (its offset)
// followed by one rotational segment per DoF about the DoF's local axis; the end-effector offset
// is a last fixed segment, so KDL's tip frame is our end effector.
#pragma once

#include <kdl/chain.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>

#include <synergy/core/chain.hpp>
#include <synergy/core/types.hpp>

namespace synergy::testing {

inline KDL::Chain to_kdl(const Chain& chain) {
  KDL::Chain out;
  for (const Joint& j : chain.joints()) {
    out.addSegment(KDL::Segment(j.name + "_offset", KDL::Joint(KDL::Joint::None),
                                KDL::Frame(KDL::Vector(j.offset.x(), j.offset.y(), j.offset.z()))));
    for (const Dof& d : j.dofs)
      out.addSegment(KDL::Segment(j.name + "." + d.name,
                                  KDL::Joint(j.name + "." + d.name, KDL::Vector::Zero(),
                                             KDL::Vector(d.axis.x(), d.axis.y(), d.axis.z()), KDL::Joint::RotAxis),
                                  KDL::Frame::Identity()));
  }
  const auto& e = chain.end_offset();
  out.addSegment(KDL::Segment("end_effector", KDL::Joint(KDL::Joint::None), KDL::Frame(KDL::Vector(e.x(), e.y(), e.z()))));
  return out;
}

inline KDL::JntArray to_kdl(const VectorQ& theta) {
  KDL::JntArray q(static_cast<unsigned>(theta.size()));
  for (Eigen::Index k = 0; k < theta.size(); ++k) q(static_cast<unsigned>(k)) = theta[k];
  return q;
}

}  // namespace synergy::testing
