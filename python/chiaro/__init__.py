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
    ShotGuide,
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
    shot_guide,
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
    "ShotGuide",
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
    "shot_guide",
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
    [("config", None), ("context", None), ("threads", None), ("max_memory", None), ("weight", None)], "pattern")
Breeze.__signature__ = _signature(
    [("pattern", _EMPTY)],
    [("config", None), ("width", None), ("height", None), ("context", None), ("threads", None), ("soften", {})],
    "motion")


@_functools.wraps(_chiaro.soften)
def soften(*args, **kwargs):
    return _chiaro.soften(*args, **kwargs)


soften.__qualname__ = "soften"


# **arrays: the [soften] keys that are not scalars, layer=[{"distance": d, "share": s}, ...]
# and palette=["#rrggbb", ...].
soften.__signature__ = _signature(
    [("pattern", _EMPTY)],
    [("width", None), ("height", None), ("config", None), ("context", None), ("threads", None),
     ("keep_layers", False), ("reassign", False), ("progress", None)],
    "soften", var_keyword="arrays")


# Signatures. pybind11 gives its callables no __text_signature__, so inspect.signature fails
# on them; each public function and method is wrapped in a Python function whose
# __signature__ is parsed from the first line of pybind11's docstring (the argument names,
# keyword-only marks and defaults the binding declares). tests/python/test_stubs.py compares
# them with __init__.pyi.

class _Default:
    """A default that is not a literal, shown as pybind11 shows it."""

    def __init__(self, text):
        self.text = text

    def __repr__(self):
        return self.text


def _split_top(text):
    parts, depth, cur = [], 0, ""
    for ch in text:
        if ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        if ch == "," and depth == 0:
            parts.append(cur.strip())
            cur = ""
        else:
            cur += ch
    if cur.strip():
        parts.append(cur.strip())
    return parts


def _binding_signature(doc, name, drop_first):
    """The inspect.Signature of pybind11's `name(a: T = d, *, b: U = e, **kwargs) -> R`, or None."""
    line = (doc or "").split("\n", 1)[0]
    if not line.startswith(name + "(") or ") -> " not in line:
        return None
    inside = line[len(name) + 1:line.rindex(") -> ")]
    P = _inspect.Parameter
    params, kind = [], P.POSITIONAL_OR_KEYWORD
    for i, part in enumerate(_split_top(inside)):
        if i == 0 and drop_first:
            continue
        if part == "*":
            kind = P.KEYWORD_ONLY
            continue
        if part.startswith("**"):
            params.append(P(part[2:].split(":")[0].strip(), P.VAR_KEYWORD))
            continue
        if part.startswith("*"):
            params.append(P(part[1:].split(":")[0].strip(), P.VAR_POSITIONAL))
            kind = P.KEYWORD_ONLY
            continue
        pname, _, rest = part.partition(":")
        default = P.empty
        if " = " in rest:
            text = rest.split(" = ", 1)[1].strip()
            try:
                default = __import__("ast").literal_eval(text)
            except (ValueError, SyntaxError):
                default = _Default(text)
        params.append(P(pname.strip(), kind, default=default))
    try:
        return _inspect.Signature(params)
    except ValueError:
        return None


def _with_signature(func, signature, name, qualname):
    @_functools.wraps(func)
    def call(*args, **kwargs):
        return func(*args, **kwargs)

    call.__name__, call.__qualname__ = name, qualname
    call.__signature__ = signature
    return call


def _sign_function(name):
    func = globals()[name]
    if not callable(func) or isinstance(func, type) or hasattr(func, "__signature__"):
        return
    sig = _binding_signature(func.__doc__, name, False)
    if sig is not None:
        globals()[name] = _with_signature(func, sig, name, name)


def _sign_class(cls):
    for attr, raw in list(vars(cls).items()):
        if attr.startswith("_"):
            continue
        if isinstance(raw, staticmethod):
            func = raw.__func__
            sig = _binding_signature(func.__doc__, attr, False)
            if sig is not None:
                setattr(cls, attr, staticmethod(_with_signature(func, sig, attr, cls.__name__ + "." + attr)))
        elif callable(raw) and not isinstance(raw, (property, type)) and not hasattr(raw, "__signature__"):
            func = getattr(cls, attr)
            sig = _binding_signature(func.__doc__, attr, True)
            if sig is not None:
                sig = sig.replace(parameters=[_inspect.Parameter("self", _inspect.Parameter.POSITIONAL_OR_KEYWORD)]
                                  + list(sig.parameters.values()))
                setattr(cls, attr, _with_signature(func, sig, attr, cls.__name__ + "." + attr))
    if "__signature__" not in vars(cls):
        init = _binding_signature(cls.__init__.__doc__, "__init__", True)
        if init is not None:
            cls.__signature__ = init


def _sun_signature():
    P = _inspect.Parameter
    keys = ["direction", "up", "colour", "centre", "offset", "tint"] + [p.name for p in parameters("sun")]
    order = ["direction", "up", "intensity", "colour", "angular_diameter", "centre", "plane_width",
             "plane_height", "mask", "density", "invert", "wrap", "offset", "rotation", "scale", "tint"]
    names = [k for k in order if k in keys] + [k for k in keys if k not in order]
    return _inspect.Signature([P("self", P.POSITIONAL_OR_KEYWORD)] + [P(k, P.KEYWORD_ONLY, default=None) for k in names])


def _render_signature():
    P = _inspect.Parameter
    names = ["width", "height", "spp", "seed", "camera", "background"]
    return _inspect.Signature([P("self", P.POSITIONAL_OR_KEYWORD)] + [P(k, P.KEYWORD_ONLY, default=None) for k in names])


Scene.set_sun = _with_signature(Scene.set_sun, _sun_signature(), "set_sun", "Scene.set_sun")
Scene.set_render = _with_signature(Scene.set_render, _render_signature(), "set_render", "Scene.set_render")
for _name in __all__:
    _obj = globals().get(_name)
    if isinstance(_obj, type) and _obj.__module__.startswith("chiaro"):
        if not issubclass(_obj, BaseException) and _obj is not Parameter:
            _sign_class(_obj)
    elif _name != "parameters":
        _sign_function(_name)
del _name, _obj
