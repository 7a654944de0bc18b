// Keep the arm away from spheres. The links are the segments between
// consecutive joint origins, base to tip (each with a radius); the repulsion
// acts at each segment's point closest to a sphere, through that point's
// Jacobian: u += Jₓᵀ w n, n the unit vector from the centre, w rising
// smoothly from 0 at `margin` clearance.
#pragma once

#include <vector>

#include "taylorik/objective.hpp"

namespace taylorik::objectives {

struct Sphere {
  Eigen::Vector3d center;  ///< m, base frame
  double radius;           ///< m, > 0
};

class Obstacles final : public Objective {
 public:
  /// \param[in] spheres     obstacles (finite centres, radius > 0)
  /// \param[in] margin      clearance (m) > 0 below which the repulsion acts
  /// \param[in] gain        strength (m/s at zero clearance) ≥ 0
  /// \param[in] link_radius the links' radius (m) ≥ 0
  explicit Obstacles(std::vector<Sphere> spheres, double margin = 0.05, double gain = 1.0,
                     double link_radius = 0.0);
  std::string name() const override;
  void add_velocity(const ObjectiveContext& c, double* u) const override;
  /// The arm at q0 must be clear of every sphere.
  void check(const Robot& robot, const Eigen::VectorXd& q0) const override;
  /// Smallest clearance (m: distance from a link's surface to a sphere's) at q.
  double clearance(const Robot& robot, const double* q) const;
  const std::vector<Sphere>& spheres() const { return spheres_; }
  double margin() const { return margin_; }
  double gain() const { return gain_; }
  double link_radius() const { return link_radius_; }

 private:
  std::vector<Sphere> spheres_;
  double margin_, gain_, link_radius_;
};

}  // namespace taylorik::objectives
