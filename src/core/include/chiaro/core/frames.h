// chiaro — frame ranges and frame file names, for render farms.
//
// A frame spec is a comma-separated list of items: "N" (one frame), "A-B" (A to B
// inclusive), "A-BxS" (every S-th frame from A). Frames outside the shot [first, last]
// are dropped (clamped to the shot); the result is sorted and without duplicates.
// An empty result, a reversed range (B < A), a zero or negative step, a number above
// kMaxFrameNumber, more than kMaxFrames frames (counted before the list is made), or any
// other text is an error. File name templates mark the frame number with a run of '#' (zero-padded
// to the run's length: "mask.####.png" -> "mask.0042.png") or with printf's "%0Nd".
#pragma once

#include <string>
#include <vector>

namespace chiaro {

/// The largest frame number (eight digits) and the most frames one spec may select.
constexpr int kMaxFrameNumber = 99999999;
constexpr long kMaxFrames = 1000000;

/// Throws chiaro::Error naming `name` (the key or option that gave the spec, e.g. "frames"
/// or the CLI's "--frames") and quoting the spec.
std::vector<int> parse_frame_spec(const std::string& spec, int first, int last, const std::string& name = "frames");

/// Whether `path` holds a frame marker (a run of '#' or "%0Nd"/"%d"): a sequence template.
bool has_frame_marker(const std::string& path);

/// Throws chiaro::Error if the template has no frame marker.
void check_frame_template(const std::string& path_template);

/// The file name of frame `frame`.
std::string frame_path(const std::string& path_template, int frame);

}  // namespace chiaro
