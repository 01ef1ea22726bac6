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

#include <string>
#include <vector>

#include "chiaro/core/context.h"
#include "chiaro/core/image.h"

namespace chiaro {

void write_image(const std::string& path, const Image& image, PixelDepth depth, const Job& job);
void write_image_with_exposure(const std::string& path, const Image& image, double seconds, PixelDepth depth,
                               const Job& job);
void write_exr(const std::string& path, const Image& image, const std::vector<bool>& half, const Job& job);

}  // namespace chiaro
