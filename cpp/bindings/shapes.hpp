// The built-in shapes (taylorik.paths: tricuspid, astroid, circle, arc, line) with
// their time scalings, sampled in one pass: s(φ(t)) and s'(φ) φ̇ at each time.
//
// Why in C++: numpy's sines are glibc's (the same bits), but each of the twenty
// array operations around them is a pass over the samples of its own: 0.29-0.35
// ms for the astroid's 10,001 samples in numpy, 0.26 ms here (timeit, one run
// each), where most of the time is the sines themselves. Here every sample is a
// few products next to its sines, with numpy's
// operations in numpy's order, so the bits are those of paths.py's shape,
// dshape and Path.phase (tests/python/test_sampling_kernels.py checks it).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace taylorik::bindings {

enum class ShapeKind { tricuspid, astroid, circle, arc, line };
enum class Timing { warp, min_jerk };

// The parameters, as taylorik.paths passes them to its shape functions:
// tricuspid, astroid: a (m); circle: r (m); arc: r (m), a0, span (rad);
// line: start x, y, z, then delta = end − start (m).
struct Shape {
  ShapeKind kind;
  double param[6];
};

// φ(t) and φ̇(t) as Path._phase computes them, operation for operation.
struct Phase {
  Timing timing;
  double T;  // the period (s)
  void at(double t, double& phi, double& dphi) const {
    constexpr double pi = M_PI;
    if (timing == Timing::warp) {  // φ = 2π sin²(πt / 2T), φ̇ = (π²/T) sin(πt / T)
      const double x = pi * t;
      const double s = std::sin(x / (2 * T));
      phi = (2 * pi) * (s * s);
      dphi = (pi * pi / T) * std::sin(x / T);
      return;
    }
    // minimum jerk: u = 10τ³ − 15τ⁴ + 6τ⁵ with τ = t / T clipped to [0, 1] (NaN kept)
    const double tau = std::min(std::max(t / T, 0.0), 1.0);
    const double tau2 = tau * tau, rest = 1 - tau;
    phi = (2 * pi) * (tau2 * tau * (10 + tau * (6 * tau - 15)));
    dphi = (60 * pi / T) * (tau2 * (rest * rest));
  }
};

// Points (rows × 3, z = 0) and velocities of `shape` timed by `phase` at t[0..rows).
inline void sample_shape(const Shape& shape, const Phase& phase, const double* t, std::ptrdiff_t rows,
                         double* pos, double* vel) {
  constexpr double pi = M_PI;
  const double a = shape.param[0];
  for (std::ptrdiff_t k = 0; k < rows; ++k) {
    double phi, dphi;
    phase.at(t[k], phi, dphi);
    double* p = pos + 3 * k;
    double* v = vel + 3 * k;
    p[2] = v[2] = 0.0;  // in the x-y plane, but for a line
    switch (shape.kind) {
      case ShapeKind::tricuspid: {  // a(2cos φ + cos 2φ), a(2sin φ − sin 2φ)
        double s1, c1, s2, c2;
        sincos(phi, &s1, &c1);
        sincos(2 * phi, &s2, &c2);
        p[0] = a * (2 * c1 + c2);
        p[1] = a * (2 * s1 - s2);
        v[0] = ((-2 * s1 - 2 * s2) * a) * dphi;
        v[1] = ((2 * c1 - 2 * c2) * a) * dphi;
        break;
      }
      case ShapeKind::astroid: {  // a cos³φ, a sin³φ (c²·c: numpy's products)
        double s, c;
        sincos(phi, &s, &c);
        const double c2 = c * c, s2 = s * s;
        p[0] = a * (c2 * c);
        p[1] = a * (s2 * s);
        v[0] = (((-3 * a) * c2) * s) * dphi;
        v[1] = (((3 * a) * s2) * c) * dphi;
        break;
      }
      case ShapeKind::circle:
      case ShapeKind::arc: {  // r(cos θ, sin θ), θ = φ or a0 + (span/2π)φ; rate k = r or r·span/2π
        const bool arc = shape.kind == ShapeKind::arc;
        const double a0 = shape.param[1], span = shape.param[2];
        const double theta = arc ? a0 + (span / (2 * pi)) * phi : phi;
        const double rate = arc ? a * span / (2 * pi) : a;
        double s, c;
        sincos(theta, &s, &c);
        p[0] = a * c;
        p[1] = a * s;
        v[0] = (-rate * s) * dphi;
        v[1] = (rate * c) * dphi;
        break;
      }
      case ShapeKind::line: {  // start + (φ/2π) delta, velocity (delta/2π) φ̇
        const double u = phi / (2 * pi);
        for (int c = 0; c < 3; ++c) {
          p[c] = shape.param[c] + u * shape.param[3 + c];
          v[c] = (shape.param[3 + c] / (2 * pi)) * dphi;
        }
        break;
      }
    }
  }
}

}  // namespace taylorik::bindings
