// Keep the arm away from spheres. The links are the segments between
// consecutive joint origins, base to tip (each with a radius); the repulsion
// acts at each segment's point closest to a sphere, through that point's
// Jacobian: u += Jₓᵀ w n, n the unit vector from the centre. w rises from 0
// (smoothly, as x³) where the clearance is margin + influence and grows
// without bound, as x³/(1 − x), as the clearance nears `margin`: a barrier
// that keeps every link at least `margin` from every sphere while the null
// space can carry the push.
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
  /// \param[in] margin      clearance (m) ≥ 0 to keep
  /// \param[in] gain        strength (m/s) ≥ 0
  /// \param[in] link_radius the links' radius (m) ≥ 0
  /// \param[in] influence   width (m) > 0 of the band beyond the margin where the push acts
  explicit Obstacles(std::vector<Sphere> spheres, double margin = 0.05, double gain = 1.0,
                     double link_radius = 0.0, double influence = 0.2);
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
  double influence() const { return influence_; }

 private:
  std::vector<Sphere> spheres_;
  double margin_, gain_, link_radius_, influence_;
};

}  // namespace taylorik::objectives
