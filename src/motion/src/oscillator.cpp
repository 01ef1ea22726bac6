#include "chiaro/core/math.h"
#include "chiaro/motion/oscillator.h"

#include <cmath>

#include "chiaro/core/error.h"

namespace chiaro {

Oscillator::Oscillator(double natural_hz, double zeta, double dt) {
  if (!(natural_hz > 0) || !(zeta > 0 && zeta < 1) || !(dt > 0)) {
    throw Error("oscillator: need natural frequency > 0, damping in (0, 1), time step > 0");
  }
  const double w = 2.0 * kPi * natural_hz, r = std::sqrt(1.0 - zeta * zeta), wd = w * r;
  const double e = std::exp(-zeta * w * dt), s = std::sin(wd * dt), c = std::cos(wd * dt);
  const double k = 1.0;  // loads are static deflections
  a_ = e * (zeta / r * s + c);
  b_ = e * s / wd;
  c_ = (2 * zeta / (w * dt) + e * (((1 - 2 * zeta * zeta) / (wd * dt) - zeta / r) * s - (1 + 2 * zeta / (w * dt)) * c)) / k;
  d_ = (1 - 2 * zeta / (w * dt) + e * ((2 * zeta * zeta - 1) / (wd * dt) * s + 2 * zeta / (w * dt) * c)) / k;
  a2_ = -e * (w / r * s);
  b2_ = e * (c - zeta / r * s);
  c2_ = (-1 / dt + e * ((w / r + zeta / (dt * r)) * s + c / dt)) / k;
  d2_ = (1 - e * (zeta / r * s + c)) / (k * dt);
}

std::vector<float> Oscillator::respond(const std::vector<float>& load) const {
  std::vector<float> u(load.size(), 0.0f);
  State s;
  for (std::size_t i = 0; i + 1 < load.size(); ++i) u[i + 1] = float(step(s, load[i], load[i + 1]));
  return u;
}

}  // namespace chiaro
