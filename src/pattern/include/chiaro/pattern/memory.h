// chiaro pattern — the optimiser's peak memory, estimated before it is constructed, so that
// a host refuses a size that would not fit instead of failing part-way (`chiaro pattern
// --max-memory`, Python's PatternOptimizer(max_memory=...), the studio's optimise).
//
// The estimate is a sum over the buffers PatternOptimizer allocates (optimizer.h; the
// figures are those of src/pattern/src/optimizer.cpp's members):
//  - frame: the full-frame buffers, so many bytes a pixel: the 16-bit guide and reference
//    counts (2 + 2), one 16-bit counts copy per thread (2 each), the summed-area tables of
//    the guide's shadow (8), of the coverage (4, sharp) and of the error (8, sharp with
//    merging); the soft objective instead per layer counts and blur (2 + 4) for the
//    reference and each thread, the soft shadow (2), its table (8) and the guide in 48-bit
//    units (8); a region adds 1 + 4, a weight map 1 + 2 (its quantised weights and their
//    sums) and 4 (the map as read). Plus the 16-px tiles' and the lattice's arrays.
//  - instances: the reference's instances, each a ShapeInstance, its recorded coverage (an
//    InstanceCoverage: one 6-byte span per triangle and row, as std::vector grows it),
//    its g and error, and the copy accept() builds next to it. The count assumed is the
//    given instances plus one for every lattice cell (an iteration creates at most one
//    instance per cell; the first, creating iteration of a dark guide comes close): it
//    grows with the lattice, not with the pixels. The spans per instance are measured by
//    rasterising a fixed sample of 64 instances drawn as the optimiser draws them (scale,
//    tilt and rotation uniform in their ranges), centred on the plane.
//  - candidates: K candidates and the merged one, each at most one creation per lattice
//    cell (a ShapeInstance and its part's bookkeeping), and the threads' union-find arrays.
//  - host: what a host holds beside the optimiser at its peak, the end: the mask image it
//    writes (a float a pixel and its encoding, 2 bytes a pixel) or the pattern file (its
//    JSON document and text, about 1 KB an instance), whichever is larger.
// Not counted: the process itself (code and libraries: about 30 MB, 140 MB once an image
// has been read or written) and the guide's file as read. bench/scale.sh compares the
// estimate with the measured peak (bench/RESULTS.md).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "chiaro/pattern/params.h"
#include "chiaro/pattern/shape.h"

namespace chiaro {

struct PatternMemoryEstimate {
  std::uint64_t frame = 0;       ///< full-frame buffers, tiles and lattice
  std::uint64_t instances = 0;   ///< the reference's instances and their coverage
  std::uint64_t candidates = 0;  ///< the K candidates' and the merged candidate's changes
  std::uint64_t host = 0;        ///< the mask or pattern file a host writes at the end
  std::uint64_t instance_count = 0;  ///< the reference's size assumed (given + lattice cells)
  double spans_per_instance = 0;     ///< the sample's mean recorded spans per instance
  std::uint64_t total() const { return frame + instances + candidates + host; }
};

/// The estimated peak bytes of optimising a `width` x `height` pattern with `params` on
/// `threads` threads (0 = all cores, as ExecutionContext), of `shapes` (empty: the built-in
/// leaf), starting from `given_instances` (a continued pattern's), with a region or not;
/// the soft objective with `soft_layers` layers (0: [soften]'s most, 4); with a weight map or not.
/// Pure: no allocation grows with the size. Throws chiaro::Error for a size outside
/// [1, PatternParams::kMaxSize].
PatternMemoryEstimate estimate_pattern_memory(int width, int height, const PatternParams& params, int threads,
                                              const std::vector<ElementalShape>& shapes = {},
                                              std::uint64_t given_instances = 0, bool region = false,
                                              int soft_layers = 0, bool weight = false);

/// The machine's available physical memory in bytes (Linux: MemAvailable of /proc/meminfo;
/// elsewhere the free physical pages), 0 when it cannot be told.
std::uint64_t available_memory_bytes();

/// Bytes as messages show them: GB of 2^30 bytes with 2 decimals ("1.25 GB"), below 0.1 GB
/// MB of 2^20 bytes with 1 ("23.4 MB").
std::string memory_text(double bytes);

/// Refuses (chiaro::Error, ErrorKind::Input) an optimisation whose estimate exceeds the
/// budget: `max_gb` GB (2^30 bytes) when > 0, else the machine's available memory
/// (`available` bytes; 0 = unknown: nothing is refused). The message names the size,
/// K, the threads, the estimate (in GB and bytes, with its parts) and the budget, and
/// ends with what to do: lower the size or the candidates, or raise `flag` (e.g.
/// "--max-memory GB": how the host's user sets the budget; "" where there is none).
void check_pattern_memory(const PatternMemoryEstimate& estimate, int width, int height, const PatternParams& params,
                          int threads, double max_gb, std::uint64_t available, const std::string& flag);

}  // namespace chiaro
