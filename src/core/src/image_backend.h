// Internal to chiaro_core: the loaded image module (image_module.cpp).
#pragma once

#include "../imageio/backend.h"

namespace chiaro {

/// The image module's Backend, loading the module on first use (once, thread-safe).
/// Throws chiaro::Error (Io) naming the module's path(s) if it cannot be loaded.
imageio::Backend& image_backend();

}  // namespace chiaro
