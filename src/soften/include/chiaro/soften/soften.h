// chiaro soften — the soft light mask: layers of foliage, each blurred by the sun's disk
// at its distance, their transmittances multiplied (docs/algorithms.md §2).
//
// Conventions: masks are linear transmittance, 0 = no light, 1 = full light. Grey mode:
// shapes are 0 and the background 1. Colour mode: each instance shows its palette colour
// on the background colour (black for a projector: the shapes are then the light).
// Each layer is rendered sharp from its instances, then blurred as
// background + kernel * (sharp - background). Beyond the frame: by default (edge
// "mirror") the sharp layer reflected across the frame's edges, as a canopy that goes on
// past the frame, so a mask dark to its edges stays dark there; with edge "open" the
// background (zero padding: a finite canopy under open sky lets light in at the edges);
// in tile mode circularly (instances crossing an edge are drawn again on the opposite
// side, so the mask tiles seamlessly; optimise the pattern with [pattern] wrap = true to
// match). Nothing wraps except in tile mode. Layers multiply.
// The same pattern, parameters and seed give the same bytes for any thread count.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "chiaro/core/context.h"
#include "chiaro/core/image.h"
#include "chiaro/pattern/optimizer.h"
#include "chiaro/pattern/shape.h"
#include "chiaro/soften/convolver.h"
#include "chiaro/soften/params.h"

namespace chiaro {

/// Gives every instance whose layer (colour) is unassigned or out of range a layer
/// (palette colour): "random" draws layers by their shares, "size" puts the largest
/// instances into the nearest layers (smallest distance) by share. Deterministic from
/// `seed`; recorded values are kept, so a hand-edited layer stays.
void assign_layers_and_colours(std::vector<ShapeInstance>& instances, const SoftenParams& params, std::uint64_t seed);

/// Each layer's blur kernel for masks of width x height, as Softener uses them (loads
/// params.filter if set); `diameters` (if not null) receives each kernel's diameter in
/// pixels. Throws chiaro::Error as Softener's constructor does.
std::vector<Image> layer_kernels(const SoftenParams& params, int width, int height,
                                 std::vector<double>* diameters = nullptr);

/// The soft objective's model (pattern/optimizer.h) of [soften] at width x height: its
/// layers' kernels and shares and its edge rule, so that the optimiser's soft mask is the
/// one Softener renders from the same instances (within float rounding). Grey mode only:
/// a palette (colour mode) throws chiaro::Error.
SoftModel soft_model(const SoftenParams& params, int width, int height);

struct SoftMask {
  Image mask;               ///< 1 channel (grey) or 3 (colour)
  std::vector<Image> sharp; ///< per layer, when asked for
  std::vector<Image> soft;
};

/// Thread safety: one Softener is used by one thread at a time (render() reuses scratch);
/// different Softeners may render at the same time from different threads, on one context
/// or several (their parallel parts take turns on a shared context's pool).
class Softener {
 public:
  /// Prepares kernels, plans and kernel spectra for masks of width x height. Loads
  /// params.filter if set. Throws chiaro::Error when a kernel is larger than the mask
  /// (naming the layer) or the filter image cannot be used. Keeps a reference to
  /// `context` (its pool): the context must outlive the Softener. The result does not
  /// depend on the context's thread count. The kernels' transforms poll `job` (a
  /// cancellation throws Error(ErrorKind::Interrupted) within one row's transform).
  Softener(const SoftenParams& params, int width, int height, ExecutionContext& context, const Job& job = {});
  ~Softener();

  /// Takes new parameters for the same size (a live preview after a [soften] change): the
  /// same results as a new Softener's, but plans and buffers are kept where the new kernels
  /// need the same transform size. Throws as the constructor does: for bad parameters or a
  /// kernel too large, with the Softener unchanged; out of memory or an FFTW failure leaves
  /// it unusable (render throws) until a set_params succeeds.
  void set_params(const SoftenParams& params, const Job& job = {});

  /// Instances need assigned layers (see assign_layers_and_colours); `shape_size` as in
  /// PatternParams. Units of work: the sharp layers (together), then one blur per layer
  /// and channel; `job` is polled before each and inside them (before each instance drawn
  /// and each row of the transforms), and progress ("layer L/N") reported after each,
  /// ending at 1. A cancellation throws Error(ErrorKind::Interrupted) within one row's
  /// transform (a mask with some layers missing is no result); the Softener stays usable.
  SoftMask render(const std::vector<ElementalShape>& shapes, const std::vector<ShapeInstance>& instances,
                  double shape_size, bool keep_layers = false, const Job& job = {});
  /// The same as render(), into `out`: a mask of this size there is overwritten in place
  /// (no allocation: an animation's frames one after another), anything else replaced. A
  /// cancellation leaves `out.mask` holding no result.
  void render_into(SoftMask& out, const std::vector<ElementalShape>& shapes, const std::vector<ShapeInstance>& instances,
                   double shape_size, bool keep_layers = false, const Job& job = {});

  const SoftenParams& params() const { return params_; }
  int width() const { return width_; }
  int height() const { return height_; }

  /// Kernel diameter of each layer, pixels.
  const std::vector<double>& kernel_diameters() const { return diameters_; }
  const Image& kernel(int layer) const { return kernels_[std::size_t(layer)]; }

 private:
  SoftenParams params_;
  int width_, height_;
  ThreadPool& pool_;
  std::vector<double> diameters_;
  std::vector<Image> kernels_;
  std::vector<std::unique_ptr<Convolver>> convolvers_;
  // Scratch reused between renders (frames of an animation).
  std::vector<std::vector<ShapeInstance>> layer_instances_;
  std::vector<std::vector<std::uint16_t>> layer_counts_;
  std::vector<char> layer_counts_zero_;  // whether a layer's counts are all 0 (left so by its blur)
  std::vector<std::vector<std::int32_t>> layer_ids_;
  std::vector<std::vector<float>> layer_scratch_;
};

}  // namespace chiaro
