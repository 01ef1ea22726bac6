// Internal to chiaro_core: the loaded image module (image_module.cpp).
#pragma once

#include "../imageio/backend.h"
#include "chiaro/core/context.h"
#include "chiaro/core/image.h"

namespace chiaro {

/// The image module's Backend, loading the module on first use (once, thread-safe).
/// Throws chiaro::Error (Io) naming the module's path(s) if it cannot be loaded.
imageio::Backend& image_backend();

/// resize_image (image.h) into `out`, made beforehand at the new size with image.channels
/// channels (its buffer first touched elsewhere, as fit_guide's caller may): the same bytes.
void resize_image_into(const Image& image, Image& out, ExecutionContext* context = nullptr);

}  // namespace chiaro
