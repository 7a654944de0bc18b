// URDF (urdfdom model) -> KDL chain. Internal to the library.
#pragma once

#include <kdl/chain.hpp>
#include <string>
#include <vector>

namespace taylorik::detail {

/// What the Robot needs from a URDF: the chain and its joints' names and limits.
struct UrdfChain {
  KDL::Chain chain;
  std::vector<std::string> joint_names;
  std::vector<double> lower, upper;
  std::vector<double> max_velocity;  // +inf where the URDF gives none
};

/// Parse URDF XML with urdfdom (its console messages are captured and passed
/// on in the exception instead of printed) and extract base -> tip.
/// \throws UrdfError naming what is wrong
UrdfChain read_urdf_chain(const std::string& xml, const std::string& base, const std::string& tip);

}  // namespace taylorik::detail
