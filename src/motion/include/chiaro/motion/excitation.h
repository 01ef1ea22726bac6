// chiaro motion — the 1/f^beta "wind" excitation (docs/algorithms.md §3, stage 1).
//
// A signal of N frames at k frames/s is made in the frequency domain: bin 0 = 0 (no
// static offset); frequency step f = k / N, bin i at i*f; for bins 1..N/2 a magnitude
// drawn from a normal distribution with mean mu = 1 / (i f)^beta and standard deviation
// m * mu (negatives clamped to 0) and a phase uniform in [-pi, pi]; the spectrum is
// completed by conjugate symmetry (bin N/2 real) and inverse-transformed (FFTW c2r) to a
// real sequence, normalised to peak |x| = 1.
//
// Note on beta: the *magnitude* falls as f^-beta, so the power spectrum falls as f^-2beta
// (the seed's algorithm, and its tuned values beta = 2 for groups, 1 for instances).
// The signal is periodic: frame t >= N is frame t mod N, and the wrap is continuous.
#pragma once

#include <cstdint>
#include <vector>

#include "chiaro/core/rng.h"

namespace chiaro {

struct ExcitationParams {
  int frames = 2000;        ///< N, >= 2
  double fps = 30.0;        ///< k, > 0
  double beta = 1.0;        ///< > 0
  double deviation = 0.1;   ///< m, the magnitudes' relative spread, [0, 1]
};

/// One excitation signal of params.frames values, peak |x| = 1 (all zero if N < 2 or the
/// drawn magnitudes are all zero). Draws N/2 normals and N/2 uniforms from `rng`.
std::vector<float> make_excitation(const ExcitationParams& params, Rng& rng);

/// Many signals of one ExcitationParams: the magnitudes' means and the FFTW plan are made
/// once (a breeze makes 5 per instance). make() returns what make_excitation returns for
/// the same rng (the same bytes) and may be called from several threads at once.
class ExcitationMaker {
 public:
  explicit ExcitationMaker(const ExcitationParams& params);  ///< throws as make_excitation does
  ~ExcitationMaker();
  ExcitationMaker(const ExcitationMaker&) = delete;
  ExcitationMaker& operator=(const ExcitationMaker&) = delete;
  std::vector<float> make(Rng& rng) const;

 private:
  ExcitationParams params_;
  std::vector<double> mean_;  ///< mu of bins 0..N/2 (bin 0 unused)
  void* plan_ = nullptr;      ///< fftwf_plan: N-point c2r, unaligned, out of place
};

}  // namespace chiaro
