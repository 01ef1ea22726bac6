// chiaro pattern — assembling an optimisation from what a user names: a guide source,
// shape sources and parameters (what `chiaro pattern` and a host such as the studio or
// the Python module do before constructing a PatternOptimizer), and the pattern file of
// its result. All functions are pure or read only the files they are given; they may be
// called from any thread.
#pragma once

#include <string>
#include <vector>

#include "chiaro/core/image.h"
#include "chiaro/pattern/optimizer.h"
#include "chiaro/pattern/params.h"
#include "chiaro/pattern/pattern_file.h"
#include "chiaro/pattern/shape.h"

namespace chiaro {

/// The built-in guide's source name (core/guide.h builtin_guide).
inline constexpr const char* kBuiltinGuide = "builtin:ellipse";
/// The size GuideInfo records for the built-in guide (it has no file of its own).
inline constexpr int kBuiltinGuideSize = 512;

/// A guide at the rendering size, and what a pattern file records about it.
struct ResolvedGuide {
  Image image;     ///< 1 channel, HSV value in [0, 1], `width` x `height`
  GuideInfo info;  ///< source, the file's own size and its content hash ("" for built-ins)
};

/// Guide resolution, the one behaviour of `chiaro pattern` and `chiaro animate`:
/// "builtin:ellipse" is drawn at the rendering size; any other source is an image path,
/// read once (a missing or unreadable file throws chiaro::Error naming it; there is no
/// silent fallback), reduced to its HSV value and resampled with filtering to the
/// rendering size. `width` (> 0) x `height` is the rendering size; `height` 0 takes the
/// guide's aspect ratio (square for the built-in; at least 1, at most
/// PatternParams::kMaxSize). A relative path is relative to the current directory, as
/// recorded in the pattern file. With `context` the resampling runs on its pool (the same
/// bytes for any thread count); so do the functions below that take one.
ResolvedGuide resolve_guide(const std::string& source, int width, int height = 0, ExecutionContext* context = nullptr);

/// The same for a guide already in memory (a host's array): `image`'s HSV value
/// (core/guide.h value_channel), resampled to the rendering size; `source` is what the
/// pattern file records ("" = "memory"), with the image's size and the content hash
/// (core/hash.h) of its HSV value channel's float32 samples.
ResolvedGuide resolve_guide(const Image& image, int width, int height = 0, const std::string& source = "",
                            ExecutionContext* context = nullptr);

/// Loads each shape source ("builtin:leaf" or a mesh path, shape.h shape_from_source),
/// oriented as `params.orient` says. Throws chiaro::Error naming a source that fails, or
/// when `sources` is empty.
std::vector<ElementalShape> load_shapes(const std::vector<std::string>& sources, const PatternParams& params);

/// Everything a PatternOptimizer is constructed from: params.width/height are the
/// resolved rendering size (the guide's), so `PatternOptimizer(std::move(a.guide.image),
/// std::move(a.shapes), a.params, ...)` optimises it.
struct PatternAssembly {
  ResolvedGuide guide;
  std::vector<ElementalShape> shapes;
  PatternParams params;
};

/// Validates `params` (throws chiaro::Error naming the key), resolves the guide at
/// params.width x params.height (height 0: the guide's aspect) and loads the shapes.
PatternAssembly assemble_pattern(const std::string& guide_source, const std::vector<std::string>& shape_sources,
                                 PatternParams params, ExecutionContext* context = nullptr);
/// The same with a guide in memory (see resolve_guide).
PatternAssembly assemble_pattern(const Image& guide, const std::vector<std::string>& shape_sources, PatternParams params,
                                 const std::string& guide_source = "", ExecutionContext* context = nullptr);

// --- continuing a saved pattern (`chiaro pattern --continue`, the studio's "optimise on") ---
//
// One code path: assemble_continuation builds what the optimiser is constructed from, and
// continue_pattern puts the pattern's state into it. Continuing a pattern P written after
// n iterations gives the same bytes as an optimiser that ran those n iterations, was given
// P's instances (optimizer.h, "Continuing") and ran on, when the parameters are P's own.

/// What continuing `pattern` is constructed from: its embedded shapes (no mesh file is
/// read), `params` (usually pattern.params with a caller's overrides; validated) and the
/// guide `guide_source` ("" = the source the pattern records) resolved at the pattern's
/// optimisation size. `params.width`/`height` must be that size (height 0 = the pattern's
/// height): otherwise chiaro::Error naming `source` (the pattern's path, for messages)
/// and both sizes. A pattern whose guide was in memory ("memory") needs `guide_source`.
PatternAssembly assemble_continuation(const Pattern& pattern, PatternParams params, const std::string& guide_source = "",
                                      const std::string& source = "the pattern", ExecutionContext* context = nullptr);
/// The same with a guide in memory (resolve_guide(image, ...)); `guide_source` is what
/// the new pattern file records ("" = the pattern's recorded source).
PatternAssembly assemble_continuation(const Pattern& pattern, const Image& guide, PatternParams params,
                                      const std::string& guide_source = "", const std::string& source = "the pattern",
                                      ExecutionContext* context = nullptr);

/// Puts `pattern`'s state into `optimizer`: set_instances(pattern.instances) (layer,
/// colour and locked kept) and set_iterations(pattern.iterations), so the next step() is
/// iteration pattern.iterations + 1 and max_iterations counts the total. Throws
/// chiaro::Error naming `source` when the optimiser's size is not the pattern's
/// optimisation size or an instance's shape is not among the optimiser's shapes.
void continue_pattern(PatternOptimizer& optimizer, const Pattern& pattern, const std::string& source = "the pattern");

/// The pattern file of the optimiser's current reference: its shapes, instances,
/// parameters (at the optimisation size), `guide`, z, iterations, `reason` and elapsed
/// time. Instances keep whatever layer and colour they hold. `weight`: the weight map's
/// record (resolve_weight's info), written as "weight" (a version-5 file) when the optimiser
/// weighs z (PatternOptimizer::has_weight: a constant map weighs nothing and is not recorded)
/// and weight.source is not empty: the one record of every host (the CLI's --weight, Python's
/// PatternOptimizer(weight=...)).
Pattern make_pattern(const PatternOptimizer& optimizer, const GuideInfo& guide, StopReason reason,
                     const GuideInfo& weight = {});

// --- the weight map (PatternOptimizer::set_weight; `chiaro pattern --weight`) ---

/// A weight map at the optimisation size and what a pattern file records about it.
struct ResolvedWeight {
  Image image;     ///< 1 channel, `width` x `height`, raw values (set_weight quantises them)
  GuideInfo info;  ///< source, the map's size and hash (a file's: file_hash; an array's: content hash)
};

/// The weight map of `path` (a 1-channel data image: an EXR with one channel Y, a grey PNG;
/// raw values, no decoding), checked as `chiaro pattern --weight` checks it: one channel,
/// exactly `width` x `height`, finite, >= 0 and not all 0 (quantise_weight). Recorded as
/// source `path` with the file's hash (core/hash.h file_hash). Messages start with `what`
/// (e.g. "--weight W.exr").
ResolvedWeight resolve_weight(const std::string& path, int width, int height, const std::string& what);
/// The same for a map in memory (a host's array), recorded as `source` ("array") with the
/// content hash of its float32 samples.
ResolvedWeight resolve_weight(Image image, int width, int height, const std::string& source, const std::string& what);

}  // namespace chiaro
