// chiaro core — stoppable image writes: write_image, write_image_with_exposure and write_exr
// (image.h, exr.h) taking a Job, for the long writes of a command that Ctrl-C must stop (a
// 4096² PNG takes ~0.5 s to encode). Implemented in image.cpp with the others.
//
// The rows are encoded in strips (imageio::kWriteStripRows, 64 rows), and before each one
// `job` is checked in (Job::check_in: its poll, then its token). Cancelled, the write stops
// within a strip, its temporary file is removed (the destination is untouched) and
// Error("write image 'PATH': interrupted", ErrorKind::Interrupted) is thrown; an exception
// from the poll (Python's KeyboardInterrupt) propagates the same way. The bytes are those
// of the calls without a Job.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "chiaro/core/context.h"
#include "chiaro/core/image.h"

namespace chiaro {

void write_image(const std::string& path, const Image& image, PixelDepth depth, const Job& job);
void write_image_with_exposure(const std::string& path, const Image& image, double seconds, PixelDepth depth,
                               const Job& job);
void write_exr(const std::string& path, const Image& image, const std::vector<bool>& half, const Job& job);

/// Fills rows [y0, y1) of an 8-bit image into `out`, one after another (width * channels
/// bytes each). Called on the writing thread, strip by strip; must not throw.
using Rows8 = std::function<void(int y0, int y1, std::uint8_t* out)>;

/// Writes a width x height x channels 8-bit image (.png, .tif or .tiff; atomically, the
/// Job checked in before each strip as above) whose rows `rows` gives a strip at a time,
/// without a whole float image or its conversion (a pattern's 8192² mask: 268 MB of floats
/// less). The bytes are those of write_image(path, image, PixelDepth::UInt8, job) of the
/// image whose samples are these bytes / 255.
void write_image_rows8(const std::string& path, int width, int height, int channels, const Rows8& rows,
                       const Job& job = Job{});

}  // namespace chiaro
