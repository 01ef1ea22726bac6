"""chiaro — dappled light for images and 3D scenes, from Python.

Images are numpy float32 arrays: (H, W) for one channel, (H, W, C) otherwise, origin
top-left. Arrays returned by chiaro view memory chiaro allocated (no copy; the array owns
it). Arrays passed in are read during the call (float32 C-contiguous input is read as it
is; anything else is converted first).

    import numpy as np, chiaro
    guide = np.zeros((256, 256), np.float32); guide[64:192, 64:192] = 1
    opt = chiaro.PatternOptimizer(guide, "builtin:leaf", width=256, seed=7, max_iterations=200)
    opt.run()
    opt.save("pattern.json")
    soft = chiaro.soften(opt.pattern())          # (256, 256) float32
    breeze = chiaro.Breeze(opt.pattern())
    frame = breeze.frame(12)

Parameters are the TOML keys of docs/parameters.md as keyword arguments, with the same
defaults, ranges and messages. Every error is a chiaro.Error: chiaro.InputError (also a
ValueError) for bad input, chiaro.FileError (also an OSError) for I/O. Long calls release
the GIL; Ctrl-C stops an optimisation within one iteration (KeyboardInterrupt), keeping
the best pattern so far, and a render within one row (Renderer.partial keeps the rows done).
Scenes: chiaro.Scene.load("scene.toml") or Scene() built from arrays; chiaro.Renderer(scene)
renders a camera or the light view to a dict of AOV arrays (the CLI EXR's values), and paints
an interpolative object's brightness: Renderer.dab (a world point), Renderer.pick (the point
under a pixel), Renderer.paint (strokes, as `chiaro paint`). chiaro.composite blends exposures
under a painted mask as `chiaro composite` (paths or arrays in, the linear result out).
Stages run on a chiaro.Context (context=...; default: one
module-wide context of all cores).
"""

from ._chiaro import (
    SUN_ANGULAR_DIAMETER,
    SUN_ANGULAR_DIAMETER_MAX,
    Breeze,
    Context,
    Error,
    FileError,
    InputError,
    Instance,
    InternalError,
    Interrupted,
    IterationStats,
    LightMask,
    Pattern,
    PatternOptimizer,
    Renderer,
    Scene,
    Shape,
    ShadingCurve,
    __version__,
    aov_channel_names,
    brush_falloff,
    builtin_guide,
    composite,
    default_context,
    exr_channel_names,
    image_module_path,
    load_strokes,
    primitive_mesh,
    read_image,
    read_image_header,
    render_mask,
    resize_image,
    save_strokes,
    soften,
    value_channel,
    write_image,
)

__all__ = [
    "SUN_ANGULAR_DIAMETER",
    "SUN_ANGULAR_DIAMETER_MAX",
    "Breeze",
    "Context",
    "Error",
    "FileError",
    "InputError",
    "Instance",
    "InternalError",
    "Interrupted",
    "IterationStats",
    "LightMask",
    "Pattern",
    "PatternOptimizer",
    "Renderer",
    "Scene",
    "Shape",
    "ShadingCurve",
    "__version__",
    "aov_channel_names",
    "brush_falloff",
    "builtin_guide",
    "composite",
    "default_context",
    "exr_channel_names",
    "image_module_path",
    "load_strokes",
    "primitive_mesh",
    "read_image",
    "read_image_header",
    "render_mask",
    "resize_image",
    "save_strokes",
    "soften",
    "value_channel",
    "write_image",
]
