// chiaro soften — the soft outputs of a saved pattern: the soft mask and, when asked, each
// layer's sharp and soft image, as `chiaro soften` and `chiaro pattern --soft-mask` write
// them. Thread-safety: soften_pattern runs on the context's pool (core/context.h); any
// number of hosts threads may call it on one context (they take turns for the workers).
#pragma once

#include <string>
#include <vector>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/image.h"
#include "chiaro/core/context.h"
#include "chiaro/pattern/pattern_file.h"
#include "chiaro/soften/soften.h"

namespace chiaro {

/// The per-layer image files in `dir`: for each layer l in [0, layers), "dir/layer<l>_sharp<ext>"
/// then "dir/layer<l>_soft<ext>", where <ext> is the extension of `output` (the soft mask's
/// path); empty when `dir` is empty.
std::vector<std::string> layer_output_paths(const std::string& dir, std::size_t layers, const std::string& output);

/// The soft mask of `pattern` at width x height. `instances` (normally pattern.instances, or
/// a copy with some layers cleared) first get the layers and colours they lack
/// (assign_layers_and_colours with the pattern's seed), in place, so the caller can record
/// them. With `keep_layers`, the result holds each layer's sharp and soft image too. `job`
/// is polled throughout (Softener): a cancellation throws Error(ErrorKind::Interrupted).
SoftMask soften_pattern(const SoftenParams& params, const Pattern& pattern, std::vector<ShapeInstance>& instances,
                        int width, int height, ExecutionContext& context, bool keep_layers = false,
                        const Job& job = {});
/// The same with a Softener that is kept (its parameters and size; the same bytes): a live
/// preview keeps one and gives it each [soften] change with Softener::set_params.
SoftMask soften_pattern(Softener& softener, const Pattern& pattern, std::vector<ShapeInstance>& instances,
                        bool keep_layers = false, const Job& job = {});

/// Stages the soft outputs in `files` (nothing is written until files.commit()): the mask
/// at `output` and, when `layers_dir` is not empty, every layer's sharp and soft image at
/// layer_output_paths(layers_dir, ...) (the folder must exist by then). `depth`: the
/// PNG/TIFF encoding (write_image); an EXR is float. `soft` must hold the layers when
/// `layers_dir` is given (soften_pattern with keep_layers). `job` stops the writing between
/// strips of rows (write_image with a Job): Error(ErrorKind::Interrupted), and the staged
/// files are removed with `files`.
void stage_soft_outputs(FileSet& files, const SoftMask& soft, const std::string& output, const std::string& layers_dir,
                        PixelDepth depth, const Job& job = {});

}  // namespace chiaro
