// chiaro soften — blur kernels: the sun's disk, or any filter image (docs/algorithms.md §2).
//
// A kernel is a 1-channel image with odd width and height, its centre pixel at the
// centre, values summing to 1. Seen from the ground the sun is a disk of angular
// diameter theta; a leaf at distance d above the receiver casts a shadow blurred by a disk
// of diameter 2 d tan(theta/2) (world units; core/sun.h, the renderer's sun disk too), i.e.
// 2 d tan(theta/2) / pixel_size pixels.
#pragma once

#include "chiaro/core/image.h"

namespace chiaro {

/// Kernel diameter in pixels for a layer at `distance` (world units) under a sun of
/// `sun_diameter_deg`, on a mask plane `plane_width` world units across `width` pixels:
/// sun_blur_diameter (core/sun.h) in pixels.
double kernel_diameter_px(double distance, double sun_diameter_deg, double plane_width, int width);

/// An anti-aliased disk of the given diameter (pixels, > 0): each pixel holds the share
/// of its area inside the disk (4x4 supersampled), normalised to sum 1. A diameter
/// below one pixel gives (close to) a single centre pixel.
Image disk_kernel(double diameter_px);

/// A filter image (any channels; its HSV value is used) scaled with filtering so that
/// its *width* spans `diameter_px` (the height keeps the aspect ratio), placed with the
/// image centre at the kernel centre, normalised to sum 1. Off-centre or elongated
/// content shifts or stretches the blur accordingly. Throws chiaro::Error if it sums to 0.
Image filter_kernel(const Image& filter, double diameter_px);

}  // namespace chiaro
