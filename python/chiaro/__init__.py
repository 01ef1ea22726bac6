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

chiaro.parameters("pattern") lists the keys of a section as the library declares them (name,
type, default, range, unit, doc); chiaro.parameters() the sections. The keyword arguments of
PatternOptimizer, soften and Breeze are those keys: inspect.signature shows them with their
defaults.
"""

import dataclasses as _dataclasses
import functools as _functools
import inspect as _inspect

from . import _chiaro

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
    "Parameter",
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
    "parameters",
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


@_dataclasses.dataclass(frozen=True)
class Parameter:
    """One key of a parameter section, as its library declares it (docs/parameters.md).

    type: "int", "seed", "float", "bool", "choice" or "text". min/max: the range of a
    number (None: unbounded), min_open/max_open: whether an end is excluded. choices: the
    allowed strings of a "choice". range: the range as the docs print it ("[2, 512]")."""

    section: str
    name: str
    type: str
    default: object
    min: "float | None"
    max: "float | None"
    min_open: bool
    max_open: bool
    choices: tuple
    range: str
    unit: str
    doc: str


def parameters(section=None):
    """parameters() -> tuple[str, ...]: the sections ("pattern", "soften", "motion", "render",
    "sun"). parameters(section) -> tuple[Parameter, ...]: its scalar keys in the docs' order.
    Unknown section: chiaro.InputError."""
    if section is None:
        return _chiaro._parameter_sections()
    return tuple(Parameter(**d) for d in _chiaro._parameters(section))


def _signature(positional, keyword, section, var_keyword=None):
    """A signature: `positional` (name, default) pairs, then keyword-only `keyword` pairs and
    the keys of `section` with their defaults, then **var_keyword."""
    P = _inspect.Parameter
    params = [P(n, P.POSITIONAL_OR_KEYWORD, default=d) for n, d in positional]
    params += [P(n, P.KEYWORD_ONLY, default=d) for n, d in keyword]
    params += [P(p.name, P.KEYWORD_ONLY, default=p.default) for p in parameters(section)]
    if var_keyword:
        params.append(P(var_keyword, P.VAR_KEYWORD))
    return _inspect.Signature(params)


_EMPTY = _inspect.Parameter.empty

# The binding's own arguments (tests/python/test_parameters.py checks them against the
# binding's docstrings), then the registry's keys.
PatternOptimizer.__signature__ = _signature(
    [("guide", "builtin:ellipse"), ("shapes", ("builtin:leaf",))],
    [("config", None), ("context", None), ("threads", None)], "pattern")
Breeze.__signature__ = _signature(
    [("pattern", _EMPTY)],
    [("config", None), ("width", None), ("height", None), ("context", None), ("threads", None), ("soften", {})],
    "motion")


@_functools.wraps(_chiaro.soften)
def soften(*args, **kwargs):
    return _chiaro.soften(*args, **kwargs)


# **arrays: the [soften] keys that are not scalars, layer=[{"distance": d, "share": s}, ...]
# and palette=["#rrggbb", ...].
soften.__signature__ = _signature(
    [("pattern", _EMPTY)],
    [("width", None), ("height", None), ("config", None), ("context", None), ("threads", None),
     ("keep_layers", False), ("reassign", False), ("progress", None)],
    "soften", var_keyword="arrays")
