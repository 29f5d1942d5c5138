#pragma once
// Synthetic measurements for the fit suites, from the closed-form laws written out here
// (Johnson, Contact Mechanics, 1985), not from the code under test: Hertz circular
// P = (4/3) E* sqrt(R) d^(3/2), Cattaneo-Mindlin Q = mu P [1 - (1 - x/x_max)^(3/2)].
#include "sg_test.hpp"

#include <cmath>
#include <random>

namespace fit_synth {

struct Curve {
  Eigen::VectorXd x, y;
};

inline double hertz_N(double E_star, double R, double d) { return d > 0 ? 4.0 / 3.0 * E_star * std::sqrt(R) * std::pow(d, 1.5) : 0.0; }

/// n rows, displacement 0..d_max, onset d0, Gaussian force noise sigma (seeded).
inline Curve hertz_curve(double E_star, double R, double d0, double d_max, int n, double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  Curve c{Eigen::VectorXd(n), Eigen::VectorXd(n)};
  for (int i = 0; i < n; ++i) {
    c.x[i] = d_max * i / (n - 1);
    c.y[i] = hertz_N(E_star, R, c.x[i] - d0) + (sigma > 0 ? noise(rng) : 0.0);
  }
  return c;
}

}  // namespace fit_synth
