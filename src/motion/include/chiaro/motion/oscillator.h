// chiaro motion — a damped single-degree-of-freedom oscillator driven by a load, by
// Duhamel's integral in its exact recursive form for a piecewise-linear load (the load
// varies linearly between frames; Chopra, "Dynamics of Structures", §5.2).
//
// Units: the load is given as its static deflection p / k, so a constant load 1 settles
// at displacement 1, and a harmonic load at resonance reaches amplitude 1 / (2 zeta).
// One step per frame; the oscillator starts at rest (u = 0, u' = 0) at frame 0.
#pragma once

#include <vector>

namespace chiaro {

class Oscillator {
 public:
  /// natural frequency in Hz (> 0), damping ratio in (0, 1), time step in seconds (> 0).
  Oscillator(double natural_hz, double damping, double dt);

  /// Displacement and velocity; {0, 0} = at rest.
  struct State {
    double u = 0.0, v = 0.0;
  };
  /// Advances one frame, the load going linearly from p0 to p1; returns the new u.
  double step(State& s, double p0, double p1) const {
    const double un = a_ * s.u + b_ * s.v + c_ * p0 + d_ * p1;
    s.v = a2_ * s.u + b2_ * s.v + c2_ * p0 + d2_ * p1;
    s.u = un;
    return un;
  }

  /// Response u at every frame of `load` (u[0] = 0).
  std::vector<float> respond(const std::vector<float>& load) const;

 private:
  double a_, b_, c_, d_;      // u_{i+1}  = a u_i + b v_i + c p_i + d p_{i+1}
  double a2_, b2_, c2_, d2_;  // v_{i+1}  = a2 u_i + b2 v_i + c2 p_i + d2 p_{i+1}
};

}  // namespace chiaro
