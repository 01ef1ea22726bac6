# Type stubs of the chiaro module (the extension chiaro._chiaro); see help(chiaro).
from os import PathLike
from typing import Any, Callable, Optional, Sequence, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str
SUN_ANGULAR_DIAMETER: float  # degrees, the default of [sun] angular_diameter and [soften] sun_diameter (0.53)
SUN_ANGULAR_DIAMETER_MAX: float  # degrees, the largest either accepts (45); the range is [0, 45] ([soften]: 0 excluded)

_Path = Union[str, PathLike[str]]
_Array = npt.ArrayLike
_Float32 = npt.NDArray[np.float32]

class Error(Exception):
    """Base class of every error chiaro raises; str(e) is the CLI's message, naming the keyword
    argument or key where the CLI's names its flag."""

class InputError(Error, ValueError):
    """Bad input: an argument, a parameter or an input file's content."""

class FileError(Error, OSError):
    """Reading or writing failed on a valid path."""

class Interrupted(Error):
    """A long call was cancelled."""

class InternalError(Error, RuntimeError):
    """A bug in chiaro."""

class Context:
    """The threads chiaro's stages run on (threads in all; 0 = all cores)."""
    def __init__(self, threads: int = 0) -> None: ...
    @property
    def threads(self) -> int: ...

def default_context() -> Context: ...

def read_image(path: _Path, *, colour: bool = False) -> _Float32:
    """Reads PNG/JPEG/TIFF/OpenEXR as float32, (H, W) or (H, W, C); colour=True: linear light
    (8/16-bit files decoded from sRGB)."""

def read_image_header(path: _Path) -> dict[str, Any]:
    """format, width, height, channels, is_float, channel_names, exposure_time."""

def write_image(path: _Path, image: _Array, depth: str = "auto", channel_names: Sequence[str] = ..., *,
                colour: bool = False) -> None:
    """Writes an image atomically; depth 'auto' | 'uint8' | 'uint16' | 'float'; colour=True: a linear
    colour image, sRGB-encoded in 8/16-bit files."""

def image_module_path() -> str:
    """Loads the image module (libchiaro_imageio.so) if needed; the path it was loaded from."""

def resize_image(image: _Array, width: int, height: int) -> _Float32: ...
def value_channel(image: _Array) -> _Float32: ...
def builtin_guide(width: int = 512, height: int = 512) -> _Float32: ...

class Instance:
    """One shape instance on the mask plane (plain values)."""
    shape: int
    x: float
    y: float
    rot_x: float
    rot_y: float
    rot_z: float
    scale: float
    layer: int
    colour: int
    locked: bool
    def __init__(self, shape: int = 0, x: float = 0.5, y: float = 0.5, rot_x: float = 0.0, rot_y: float = 0.0,
                 rot_z: float = 0.0, scale: float = 1.0, layer: int = -1, colour: int = -1,
                 locked: bool = False) -> None: ...
    def __eq__(self, other: object) -> bool: ...

class Shape:
    """An elemental shape normalised into shape space."""
    @staticmethod
    def load(source: _Path, orient: str = "auto") -> Shape: ...
    @staticmethod
    def from_mesh(vertices: _Array, triangles: _Array, source: str = "array", orient: str = "auto") -> Shape: ...
    @property
    def source(self) -> str: ...
    @property
    def hash(self) -> str: ...
    @property
    def vertices(self) -> _Float32: ...
    @property
    def triangles(self) -> npt.NDArray[np.uint32]: ...

class IterationStats:
    iteration: int
    elapsed_s: float
    z_reference: float
    z_min: float
    z_max: float
    accepted: bool
    instances: int

class Pattern:
    """PATTERN.json in memory."""
    shapes: list[Shape]
    instances: list[Instance]
    params: dict[str, Any]
    guide: dict[str, Any]
    z: float
    iterations: int
    stop_reason: str
    elapsed_s: float
    def __init__(self) -> None: ...
    @staticmethod
    def load(path: _Path) -> Pattern: ...
    @staticmethod
    def from_json(text: str, source: str = "<string>") -> Pattern: ...
    def to_json(self, include_timing: bool = True) -> str: ...
    def save(self, path: _Path, include_timing: bool = True) -> None: ...
    def render_mask(self, width: Optional[int] = None, height: Optional[int] = None) -> _Float32: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...

class PatternOptimizer:
    """The stochastic pattern optimisation (chiaro pattern); params are the [pattern] keys.

    Pickles (and copy.copy / copy.deepcopy) as its reference, guide, parameters, iteration
    count, [soften] and region, and resumes as `chiaro pattern --continue` does: the same
    further iterations as the original's. Unpickled on the module-wide context; elapsed_s
    (and so a time_limit) counts from its own first iteration."""
    def __getstate__(self) -> tuple[Any, ...]: ...
    def __setstate__(self, state: tuple[Any, ...]) -> None: ...
    def __init__(self, guide: Union[_Path, _Array] = "builtin:ellipse",
                 shapes: Union[_Path, Shape, Sequence[Union[_Path, Shape]]] = ("builtin:leaf",), *,
                 config: Optional[_Path] = None, context: Optional[Context] = None,
                 threads: Optional[int] = None, max_memory: Optional[float] = None,
                 weight: Union[None, _Path, _Array] = None, **params: Any) -> None: ...
    def step(self) -> IterationStats: ...
    def run(self, *, time_limit: Optional[float] = None, max_iterations: Optional[int] = None,
            target_z: Optional[float] = None,
            callback: Optional[Callable[[IterationStats], Optional[bool]]] = None) -> str: ...
    def cancel(self) -> None: ...
    def set_region(self, *, rect: Optional[tuple[int, int, int, int]] = None,
                   mask: Optional[_Array] = None) -> None:
        """Optimises only inside rect=(x0, y0, x1, y1) (pixels [x0, x1) x [y0, y1)) or the pixels > 0 of mask (H, W)."""
    def clear_region(self) -> None:
        """Optimises the whole image again."""
    @property
    def region(self) -> Optional[_Float32]:
        """The region, (H, W) float32, 1 inside and 0 outside; None when there is none."""
    @property
    def weight(self) -> Optional[_Float32]:
        """The weight map as used ((H, W) float32, quantised); None without one (or a constant one)."""
    @property
    def z_in_region(self) -> float:
        """z over the region's pixels only (the whole image's z without a region)."""
    def reference_mask(self) -> _Float32: ...
    instances: list[Instance]
    @property
    def shapes(self) -> list[Shape]: ...
    @property
    def params(self) -> dict[str, Any]: ...
    @property
    def z(self) -> float: ...
    @property
    def iterations(self) -> int: ...
    @property
    def elapsed_s(self) -> float: ...
    @property
    def threads(self) -> int: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    def pattern(self) -> Pattern: ...
    def save(self, path: _Path, include_timing: bool = True) -> None: ...

class Parameter:
    """One key of a parameter section, as its library declares it (docs/parameters.md)."""
    section: str
    name: str
    type: str
    default: Any
    min: Optional[float]
    max: Optional[float]
    min_open: bool
    max_open: bool
    choices: tuple[str, ...]
    range: str
    unit: str
    doc: str

@overload
def parameters() -> tuple[str, ...]: ...
@overload
def parameters(section: str) -> tuple[Parameter, ...]: ...

def render_mask(pattern: Pattern, width: Optional[int] = None, height: Optional[int] = None) -> _Float32: ...

def soften(pattern: Union[Pattern, PatternOptimizer, _Path], *, width: Optional[int] = None,
           height: Optional[int] = None, config: Optional[_Path] = None, context: Optional[Context] = None,
           threads: Optional[int] = None,
           keep_layers: bool = False, reassign: bool = False,
           progress: Optional[Callable[[float, str], Optional[bool]]] = None,
           **params: Any) -> Union[_Float32, dict[str, Any]]: ...

class Breeze:
    """A pattern moving in a breeze (chiaro animate); frame(n) is the soft mask of frame n."""
    def __init__(self, pattern: Union[Pattern, PatternOptimizer, _Path], *, config: Optional[_Path] = None,
                 width: Optional[int] = None, height: Optional[int] = None, context: Optional[Context] = None,
                 threads: Optional[int] = None,
                 soften: dict[str, Any] = ..., **motion: Any) -> None: ...
    def frame(self, n: int, *, progress: Optional[Callable[[float, str], Optional[bool]]] = None) -> _Float32:
        """The soft mask of frame n in [0, shot_length]; Ctrl-C and progress as soften's."""
    def instances(self, n: int) -> list[Instance]: ...
    def excitations(self, n: int) -> dict[str, float]: ...
    @property
    def shot_length(self) -> int: ...
    @property
    def fps(self) -> float: ...
    @property
    def current_frame(self) -> int: ...
    @property
    def groups(self) -> list[int]: ...
    @property
    def shape(self) -> tuple[int, int]:
        """(height, width) of the frames, numpy's order."""
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...

class ShadingCurve:
    """The interpolative material's shading curve f_s (monotone cubic through control points)."""
    def __init__(self, points_or_preset: Union[str, Sequence[tuple[float, float]]] = "linear") -> None: ...
    @staticmethod
    def preset_names() -> list[str]: ...
    def evaluate(self, x: Union[float, _Array]) -> Union[float, _Float32]: ...
    def __call__(self, x: float) -> float: ...
    @property
    def points(self) -> list[tuple[float, float]]: ...
    @property
    def tangents(self) -> list[float]: ...

_V3 = Sequence[float]

class Scene:
    """A scene: objects, the sun with its mask plane, ambient fill, cameras, render settings.

    Pickles (and copy.copy / copy.deepcopy) by its file form: the scene file's text, its
    absolute path (relative paths in it resolve against that folder in any process), and the
    sun, render settings, ambient fill and brightness edits set since it was loaded. The
    file as it is when pickled is read; a Scene() built from arrays, or one with objects or
    cameras added, raises TypeError."""
    def __getstate__(self) -> tuple[Any, ...]: ...
    def __setstate__(self, state: tuple[Any, ...]) -> None: ...
    def __init__(self) -> None:
        """An empty scene to build from arrays."""
    def add_object(self, name: str, vertices: _Array, triangles: _Array, *, normals: Optional[_Array] = None,
                   uvs: Optional[_Array] = None, translate: _V3 = (0, 0, 0), rotate: _V3 = (0, 0, 0),
                   scale: Union[float, _V3] = 1.0, albedo: _V3 = (0.8, 0.8, 0.8), material: str = "lambert",
                   dim: Optional[_V3] = None, mid: Optional[_V3] = None, high: Optional[_V3] = None,
                   curve: Union[None, ShadingCurve, str, Sequence[tuple[float, float]]] = None,
                   spacing: float = 0.0, brightness: Optional[_Path] = None,
                   transform: Optional[_Array] = None) -> int:
        """Adds a Lambert object from object-space arrays, placed as an [[object]]; returns its index."""
    def add_camera(self, name: str, *, position: _V3, look_at: Optional[_V3] = None, direction: Optional[_V3] = None,
                   up: _V3 = (0, 1, 0), fov: float = 40.0, orthographic: bool = False, width: float = 4.0) -> None: ...
    def set_sun(self, *, direction: Optional[_V3] = None, up: Optional[_V3] = None, intensity: Optional[float] = None,
                colour: Union[None, str, _V3] = None, angular_diameter: Optional[float] = None,
                centre: Optional[_V3] = None, plane_width: Optional[float] = None,
                plane_height: Optional[float] = None, mask: Optional[_Path] = None, density: Optional[float] = None,
                invert: Optional[bool] = None, wrap: Optional[str] = None, offset: Optional[Sequence[float]] = None,
                rotation: Optional[float] = None, scale: Optional[float] = None,
                tint: Union[None, str, _V3] = None, filter: Optional[str] = None) -> None:
        """Changes the [sun] keys given, validated as a scene file's [sun] (gobo controls included)."""
    @property
    def sun(self) -> dict[str, Any]:
        """The [sun] as set_sun's keywords."""
    def set_ambient(self, *, colour: Optional[_V3] = None, sky: Optional[_V3] = None,
                    ground: Optional[_V3] = None) -> None:
        """The [ambient] fill (linear); colour sets sky and ground alike."""
    def set_render(self, *, width: Optional[int] = None, height: Optional[int] = None, spp: Optional[int] = None,
                   seed: Optional[int] = None, camera: Optional[str] = None,
                   background: Union[None, str, _V3] = None) -> None:
        """Changes the [render] keys given, validated as a scene file's [render]."""
    @staticmethod
    def load(path: _Path) -> Scene:
        """Reads and validates a TOML scene (as `chiaro render --scene`)."""
    @staticmethod
    def builtin() -> Scene:
        """The built-in demo scene."""
    @property
    def path(self) -> str: ...
    @property
    def objects(self) -> list[str]:
        """The objects' names, in order."""
    @property
    def cameras(self) -> list[str]:
        """The cameras' names."""
    @property
    def render_settings(self) -> dict[str, Any]:
        """The [render] table: width, height, spp, seed, camera."""
    @property
    def mask(self) -> str:
        """sun.mask ('' = none)."""
    def brightness(self, object: Union[int, str]) -> Optional[_Float32]:
        """The edited brightness of an interpolative object, one value per sample; None without edits."""
    def sample_positions(self, object: Union[int, str]) -> dict[str, _Float32]:
        """Where an interpolative object's samples lie: positions (N, 3) and normals (N, 3), world space."""
    def set_brightness(self, object: Union[int, str], values: Optional[_Array]) -> None:
        """Replaces the edits by values (N,) in [0, 1]; None removes them."""
    def load_brightness(self, object: Union[int, str], path: _Path) -> None:
        """Replaces the edits by a .cbrt file (version 1 or 2)."""
    def save_brightness(self, object: Union[int, str], path: _Path) -> None:
        """Writes the edits as a version 2 .cbrt (atomic)."""

class LightMask:
    """A light mask framed by a scene's sun."""
    def __init__(self, image: _Array, scene: Scene) -> None:
        """A mask from an array (H, W) or (H, W, 3/4), framed by the scene's sun (values copied)."""
    @staticmethod
    def load(path: _Path, scene: Scene) -> LightMask: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...

_Mask = Union[None, bool, _Path, _Array, LightMask]

class Renderer:
    """The ray tracer of a scene; keeps the scene and the context alive. Results are dicts of
    (H, W) float32 arrays keyed by the AOV channel names (aov_channel_names())."""
    def __init__(self, scene: Scene, context: Optional[Context] = None, *, threads: Optional[int] = None) -> None: ...
    def render(self, camera: Optional[str] = None, *, width: Optional[int] = None, height: Optional[int] = None,
               spp: Optional[int] = None, seed: Optional[int] = None, mask: _Mask = None,
               view: str = "edited", aovs: Union[None, str, Sequence[str]] = None,
               pattern: Union[None, Pattern, _Path] = None) -> dict[str, _Float32]:
        """Renders a camera; mask None = the scene's sun.mask, False = none. pattern: lit as `chiaro render
        --pattern` (its mask, or mask = a path or an array made from it, on the plane it records; a
        shot fit's recorded plane wins over the scene's with a UserWarning). Ctrl-C: KeyboardInterrupt
        within one row (the rows done in `partial`); cancel(): returns the partial image, complete False."""
    def light_view(self, *, width: Optional[int] = None, height: Optional[int] = None, spp: Optional[int] = None,
                   seed: Optional[int] = None, mask: _Mask = False, view: str = "edited",
                   aovs: Union[None, str, Sequence[str]] = None) -> dict[str, _Float32]:
        """The orthographic view from the sun framed as the mask plane (`chiaro lightview`)."""
    def default_brightness(self, object: Union[int, str], mask: _Mask = None) -> _Float32:
        """f_s of an interpolative object's samples under the sun, lights and mask (a copy)."""
    def dab(self, object: Union[None, int, str], position: _V3, mode: str = "increase", *, radius: float = 0.1,
            amount: float = 0.2, alpha: float = 1.0, falloff: str = "smooth", mask: _Mask = None) -> int:
        """One brush dab ('increase', 'decrease', 'restore') at a world point on an interpolative
        object's edited brightness (None: the only one); samples at distance d < radius move towards
        the target by alpha * brush_falloff(d, radius, falloff). Edits start at f_s. Returns samples changed."""
    def pick(self, x: float, y: float, camera: Optional[str] = None, *, width: Optional[int] = None,
             height: Optional[int] = None) -> Optional[dict[str, Any]]:
        """The surface at image position (x, y) (pixels, top-left origin) of a camera's image:
        dict(object, name, triangle, uv, position) or None."""
    def paint(self, strokes: Union[_Path, Sequence[dict[str, Any]]], object: Union[None, int, str] = None, *,
              mask: _Mask = None) -> dict[str, int]:
        """Applies strokes (a stroke file or stroke dicts) as `chiaro paint`: dict(dabs, missed, samples_changed)."""
    def cancel(self) -> None: ...
    @property
    def complete(self) -> bool: ...
    @property
    def rows_done(self) -> int: ...
    @property
    def partial(self) -> Optional[dict[str, _Float32]]: ...
    @property
    def scene(self) -> Scene: ...
    @property
    def context(self) -> Context: ...
    @property
    def threads(self) -> int: ...

class ShotGuide:
    """The pull-back of a painting over a camera's view (chiaro.shot_guide, `chiaro shot`)."""
    @property
    def guide(self) -> _Float32:
        """The mask-space guide, (H, W) float32 in [0, 1]."""
    @property
    def weight(self) -> _Float32:
        """The weight: camera pixels per texel, (H, W) float32."""
    @property
    def view(self) -> dict[str, Any]:
        """The mask plane's frame as a VIEW.json dict."""
    @property
    def samples(self) -> int: ...
    @property
    def unseen(self) -> int: ...
    @property
    def scene_plane(self) -> bool: ...

def shot_guide(scene: Scene, camera: Optional[str], painting: Union[_Path, _Array], size: tuple[int, int], *,
               spp: Optional[int] = None, unseen_value: Optional[float] = None, unseen_weight: float = 0.02,
               context: Optional[Context] = None, threads: Optional[int] = None) -> ShotGuide:
    """The pull-back of `painting` through `camera` of `scene` onto a mask of `size` (docs/shot.md)."""

def primitive_mesh(name: str) -> dict[str, npt.NDArray[Any]]:
    """The procedural mesh of `primitive = name`: vertices, triangles, normals, uvs."""
def brush_falloff(d: float, radius: float, falloff: str = "smooth") -> float:
    """The dab falloff for d < radius, else 0: (1 - d^2/radius^2)^2 ('smooth'), 1 - d/radius
    ('linear'), 1 ('constant')."""
def load_strokes(path: _Path) -> list[dict[str, Any]]:
    """Reads a stroke file (`chiaro paint --strokes`): camera, size, mode, radius, amount, alpha,
    falloff (only when not 'smooth'), path."""
def save_strokes(path: _Path, strokes: Sequence[dict[str, Any]]) -> None:
    """Writes stroke dicts (validated as a stroke file) for `chiaro paint --strokes`, atomically."""
def aov_channel_names() -> list[str]: ...
def exr_channel_names() -> list[str]: ...

def composite(exposures: Sequence[Union[_Path, _Array]], *, mask: Union[None, _Path, _Array] = None,
              mask_colors: Union[None, str, Sequence[str]] = None, mask_tolerance: float = 0.1,
              weights: Optional[Sequence[Union[_Path, _Array]]] = None, blend: str = "pyramid", feather: float = 0.0,
              levels: int = 0, transition: float = 16.0, normalize_exposure: bool = False,
              output: Optional[_Path] = None, depth: int = 8, context: Optional[Context] = None,
              threads: Optional[int] = None) -> _Float32:
    """Blends exposures (paths, or linear arrays) under an index mask or weight masks (paths or
    arrays of a mask file's values) as `chiaro composite` (its flags as keywords, same defaults;
    messages name the keywords where the CLI's name its flags); returns the linear result (the
    values of the CLI's EXR). output:
    also written there as the CLI's -o (depth 8 or 16 for PNG/TIFF)."""
