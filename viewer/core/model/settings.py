"""The one table of scene settings (docs/spec.md §5): a row per setting — its key, kind,
default, valid range, help, the commands that take it, when a scene ignores it, when the
metadata stores it and the window's slider.

Everything about a setting that is not its use comes from its row: the command line's flags
and their help (viewer.cli.flags), the simple checks and their messages (``Setting.check``),
the params-file keys (viewer.io.paramsfile), the refusal of a flag the scene would ignore
(viewer.core.model.applicable), what a file's metadata records (Scene.to_dict), the window's
slider spans (viewer.preview.controls) and the flag tables of README.md and docs/settings.md
(viewer.core.model.settingsdocs, kept current by a test). A new simple setting is one row
here, a field of its record (viewer.core.model.records) and its use.

numpy-free; imports only the model's checks and @frozen.
"""

from __future__ import annotations

import math


from .checks import choice, finite, in_range, integer, number
from .frozen import Frozen, frozen

RENDER, PREVIEW, SNIPPET = "render", "preview", "snippet"
SCENE_COMMANDS = (RENDER, PREVIEW)  # the commands that draw a whole scene
EVERY_COMMAND = (RENDER, PREVIEW, SNIPPET)


@frozen
class Setting(Frozen):
    """One scene setting.

    Attributes
    ----------
    key : str
        The attribute and params-file key (``F0_min``); the flag is ``--`` + key with ``-``
        for ``_`` (``--F0-min``).
    group : str
        Where the setting belongs: ``noise``, ``band``, ``frame``, ``spectrum``, ``filter``,
        ``camera``, ``signal``, ``generator``, ``mesh``, ``solid``.
    kind : str
        ``number`` (a float in [low, high], ``(`` with open_low; no bounds: finite),
        ``integer`` (low … high), ``choice`` (one of choices), ``switch`` (on or off) or
        ``text`` (parsed where it is used: the size, a vector, a seed, a file or name).
    default : object
        The value a scene has without it; ``shown`` is how the docs print it.
    help : str
        What it is, without its range and default (both are added from the row).
    unit : str
        Its unit, or "".
    low, high : float or None
        The valid range of a number or integer.
    open_low : bool
        The range excludes low.
    choices : tuple of str
        The values of a choice.
    valid : str
        The valid values in words, where the kind cannot say them itself.
    metavar : str or None
        The flag's value in --help.
    commands : tuple of str
        The commands that take the flag.
    unused : callable or None
        ``unused(scene)`` → why the scene ignores the setting, or None where it uses it:
        render and snippet refuse such an explicit flag (viewer.core.model.applicable).
    slider : tuple or None
        The window's slider: (low, high, logarithmic); typed entry reaches the whole range.
    negatable : bool
        A switch that also has ``--no-FLAG``.
    stored : callable or None
        ``stored(scene)``: whether the file's metadata (Scene.to_dict) records the setting
        for this scene; None: it is stored another way (the noise's parameters under
        ``params``, the size as width and height, the node's inputs under ``blender``).
    """

    key: str
    group: str
    kind: str
    default: object
    help: str
    unit: str = ""
    low: float | None = None
    high: float | None = None
    open_low: bool = False
    choices: tuple = ()
    valid: str = ""
    shown: str = ""
    metavar: str | None = None
    commands: tuple = EVERY_COMMAND
    unused: object = None  # a callable, or None
    slider: tuple | None = None
    negatable: bool = False
    stored: object = None  # a callable, or None

    @property
    def flag(self) -> str:
        return "--" + self.key.replace("_", "-")

    @property
    def name(self) -> str:
        """The flag without its dashes, as ParamError names it."""
        return self.flag[2:]

    def check(self, value):
        """`value` as this setting's type within its range, or ParamError naming the flag.
        Text settings are parsed where they are used and returned as given."""
        if self.kind == "number":
            if self.low is None:
                return finite(self.name, value)
            return in_range(self.name, value, self.low, self.high, open_low=self.open_low)
        if self.kind == "integer":
            return integer(self.name, value, self.low, self.high)
        if self.kind == "choice":
            return choice(self.name, value, self.choices)
        return value

    @property
    def range_text(self) -> str:
        """The valid values in words: ``(0, 1e6]``, ``0 … 16``, ``one of …``, ``finite``."""
        if self.valid:
            return self.valid
        if self.kind == "number":
            if self.low is None:
                return "finite"
            return f"{'(' if self.open_low else '['}{number(self.low)}, {number(self.high)}]"
        if self.kind == "integer":
            return f"{self.low} … {self.high}"
        if self.kind == "choice":
            return "one of " + ", ".join(self.choices)
        return ""

    @property
    def default_text(self) -> str:
        if self.shown:
            return self.shown
        if self.kind == "switch":
            return "on" if self.default else "off"
        return "—" if self.default is None else number(self.default) \
            if isinstance(self.default, float) else str(self.default)

    def help_text(self) -> str:
        """--help's line: what it is, its unit, valid values and default."""
        unit = f", {self.unit}" if self.unit else ""
        valid = f", {self.range_text}" if self.range_text else ""
        return f"{self.help}{unit}{valid} (default {self.default_text})"


# ``unused`` rules: why a scene ignores a setting (None: it uses it)
def _mesh_view(scene) -> bool:
    return scene.view in ("mesh", "mesh-uv")


def _not_phasor(scene):
    return None if scene.signal == "phasor" else \
        f"applies to --signal phasor only, got --signal {scene.signal}"


def _not_square(scene):
    if scene.signal == "phasor" and scene.profile == "square":
        return None
    profile = f" --profile {scene.profile}" if scene.signal == "phasor" else ""
    return f"applies to --signal phasor --profile square only, got --signal {scene.signal}{profile}"


def _not_blender(scene):
    return None if scene.generator == "blender" else "applies to --generator blender only"


def _solid_in_mesh(scene):
    return "the mesh views draw from solid noise's stream already (--surface-noise solid " \
           "slices it by the tangent plane): drop --dim 3" if _mesh_view(scene) \
        and scene.dim == 3 else None


def _not_solid(scene):
    return None if scene.dim == 3 else \
        "applies to --dim 3 only (the slice's height), got --dim 2"


def _not_directed(scene):
    directed = (scene.dim == 3 or _mesh_view(scene)) and (
        scene.generator == "blender" or scene.params.mode == "anisotropic")
    return None if directed else \
        "applies to anisotropic noise at --dim 3 or in the mesh views only"


def _solid_band(scene) -> bool:
    return scene.dim == 3 and scene.params.band_limited


def _not_solid_band(scene):
    return None if _solid_band(scene) else \
        "applies to --dim 3 --mode band-limited only"


def _not_flat_l09(scene):
    return None if scene.generator == "l09" and scene.dim == 2 and not _mesh_view(scene) \
        else "applies to the l09 generator's 2-D noise only (not --dim 3, the mesh views or " \
             "--generator blender)"


def _not_mesh(scene):
    return None if _mesh_view(scene) else \
        "applies to --view mesh and --view mesh-uv (--bake-uv) only"


def _not_surface_noise(scene):
    return None if _mesh_view(scene) and scene.surface_noise == "surface" else \
        "applies to the mesh views' surface noise only (--view mesh or mesh-uv, " \
        "--surface-noise surface)"


def _signal_in_mesh(scene):
    return "the mesh views draw the noise's value only (--signal value)" \
        if _mesh_view(scene) and scene.signal != "value" else None


def _views(*views: str, name: str = ""):
    """A rule: the setting applies to `views` only (`name`: how the message says them)."""
    said = name or " and ".join(f"--view {view}" for view in views)
    return lambda scene: None if scene.view in views else \
        f"applies to {said} only, got --view {scene.view}"


_SPECTRA = ("kernel-spectrum", "noise-spectrum", "periodogram", "panels")  # panels: 2 spectra
_not_spectral = _views(*_SPECTRA, name="the spectrum views (kernel-spectrum, noise-spectrum, "
                                        "periodogram, panels)")


def _not_filtered(scene):
    return None if scene.filter else "applies to --filter only"


def _not_band(scene):
    band = scene.params.band_limited or any(layer.params.band_limited for layer in scene.layers)
    return None if band else f"applies to --mode band-limited only, got --mode {scene.params.mode}"


def _zoom_in_plane(scene):
    return "the plane view's camera frames it (--camera-height, --pitch, --fov, --yaw), " \
        "not --zoom" if scene.view == "plane" else None


def _always(scene) -> bool:
    return True


def _differs(key: str):
    """Stored only when not its default (files made before the setting stay as they were)."""
    return lambda scene: getattr(scene, key) != BY_KEY[key].default


def _camera_view(scene) -> bool:
    return scene.view == "plane" or _mesh_view(scene)


def _directed(scene) -> bool:
    return scene.direction is not None and (scene.dim == 3 or _mesh_view(scene))


HALF_PI = math.pi / 2
MODES = ("anisotropic", "isotropic", "band-limited", "spectrum-table")
VIEWS = ("noise", "kernel", "kernel-spectrum", "noise-spectrum", "periodogram", "panels", "plane",
         "mesh", "mesh-uv")  # docs/spec.md §4
SURFACE_NOISES = ("surface", "solid")  # the mesh views' noises (docs/spec.md §13)
SIGNALS = ("value", "imag", "phase", "intensity", "phasor")
PROFILES = ("sine", "sawtooth", "square")
GENERATORS = ("l09", "blender")
COLORMAPS = ("grey", "viridis", "magma", "inferno", "plasma", "cividis")
KERNEL_WINDOWS = ("truncated", "smooth")  # the kernel's window at its radius (docs/spec.md §2)

SETTINGS: tuple[Setting, ...] = (
    # one noise's parameters (docs/spec.md §2)
    Setting("K", "noise", "number", 1.0, "envelope magnitude", low=1e-10, high=1e10,
            slider=(0.01, 100.0, True)),
    Setting("a", "noise", "number", 0.05, "envelope width, also the bandwidth", "1/px",
            low=0.001, high=1.0, slider=(0.001, 1.0, True)),
    Setting("F0", "noise", "number", 0.0625, "carrier frequency", "cycles/px", low=0.0,
            high=1.0, slider=(0.0, 1.0, False)),
    Setting("omega0", "noise", "number", math.pi / 4, "carrier orientation, counter-clockwise "
            "from +x", "rad", valid="finite (beyond ±2π reduced mod 2π)", shown="π/4",
            slider=(0.0, 2 * math.pi, False)),
    Setting("impulses", "noise", "number", 64.0, "mean impulses per grid cell", low=1e-6,
            high=1024.0, slider=(0.1, 1024.0, True)),
    Setting("mode", "noise", "choice", "anisotropic", "the kernels' orientations and "
            "frequencies: anisotropic (all at ω0, F0), isotropic (each its own orientation), "
            "band-limited (the ranges below), spectrum-table (atoms from a params file)",
            choices=MODES),
    Setting("seed", "noise", "text", 0, "global offset added to every cell seed",
            valid="0 … 4294967295, or random"),
    Setting("kernel_window", "noise", "choice", "truncated", "the kernels' end at the radius "
            "r: truncated (the paper's cut where the envelope falls to 0.05) or smooth (the "
            "envelope tapered to 0 over 0.8 r … r, continuous with its slope: no disc edges)",
            choices=KERNEL_WINDOWS, metavar="WINDOW", unused=_not_flat_l09),
    Setting("F0_min", "band", "number", 0.05, "band-limited: lowest kernel frequency",
            "cycles/px", low=0.0, high=1.0, valid="0 … F0-max", slider=(0.0, 1.0, False),
            unused=_not_band),
    Setting("F0_max", "band", "number", 0.1, "band-limited: highest kernel frequency",
            "cycles/px", low=0.0, high=1.0, valid="F0-min … 1", slider=(0.0, 1.0, False),
            unused=_not_band),
    Setting("omega_min", "band", "number", 0.0, "band-limited: lowest orientation", "rad",
            valid="finite, ≤ omega-max", slider=(-math.pi, 2 * math.pi, False), unused=_not_band),
    Setting("omega_max", "band", "number", math.pi, "band-limited: highest orientation", "rad",
            valid="omega-min … omega-min + 2π", shown="π",
            slider=(-math.pi, 2 * math.pi, False), unused=_not_band),
    # the design and the frame (docs/spec.md §1, §4, §7)
    Setting("tileable", "frame", "switch", False, "periodic over the output (W×H output "
            "pixels): seamless tiles", commands=SCENE_COMMANDS, stored=_always),
    Setting("colormap", "frame", "text", "grey", "colour map of the display values; a params "
            "file may give a list of stops", valid="one of " + ", ".join(COLORMAPS),
            commands=SCENE_COMMANDS, stored=_always),
    Setting("filter", "filter", "switch", False, "anti-aliased: each pixel the noise's average "
            "over a Gaussian pixel", shown="off (render), on (preview)",
            commands=EVERY_COMMAND, negatable=True, stored=lambda scene: scene.filter),
    Setting("filter_width", "filter", "number", 0.5, "the pixel filter's standard deviation "
            "(0.5 passes 0.29 at Nyquist: no aliasing, softer; 0.289, a box pixel's, passes "
            "0.66: sharper, leaks more)",
            "output px", low=0.0, high=1e3, open_low=True, metavar="S",
            commands=EVERY_COMMAND, slider=(0.05, 5.0, True), stored=lambda scene: scene.filter,
            unused=_not_filtered),
    Setting("camera_height", "camera", "number", 100.0, "plane view: camera height",
            "noise px", low=0.0, high=1e6, open_low=True, metavar="H",
            commands=SCENE_COMMANDS, slider=(1.0, 1e4, True),
            stored=lambda scene: scene.view == "plane", unused=_views("plane")),
    Setting("pitch", "camera", "number", 20.0, "plane view: the camera's tilt below the "
            "horizon (mesh view: the orbit's elevation, [-90, 90])", "degrees",
            valid="(0, 90]", metavar="DEG",
            commands=SCENE_COMMANDS, stored=_camera_view, unused=_views("plane", "mesh")),
    Setting("fov", "camera", "number", 60.0, "plane and mesh views: vertical field of view",
            "degrees", low=1.0, high=150.0, metavar="DEG", commands=SCENE_COMMANDS,
            slider=(1.0, 150.0, False), stored=_camera_view, unused=_views("plane", "mesh")),
    Setting("yaw", "camera", "number", 0.0, "plane view: heading; mesh view: the orbit's "
            "azimuth", "degrees", metavar="DEG", commands=SCENE_COMMANDS,
            slider=(-180.0, 180.0, False), stored=_camera_view, unused=_views("plane", "mesh")),
    Setting("size", "frame", "text", "512", "N or WxH pixels", valid="1 … 65536",
            commands=SCENE_COMMANDS),
    Setting("center", "frame", "text", "0,0", "view centre", "px, y up", metavar="X,Y",
            valid="two finite numbers", commands=SCENE_COMMANDS, stored=_always),
    Setting("zoom", "frame", "number", 1.0, "output pixels per noise px (a snippet bakes it; "
            "Blender's node: the host's view block)", low=0.0, high=1e6,
            open_low=True, commands=EVERY_COMMAND, stored=_always, unused=_zoom_in_plane),
    Setting("view", "frame", "choice", "noise", "what to draw (docs/spec.md §4); panels writes "
            "2W×2H: the four views, each --size", choices=VIEWS, commands=SCENE_COMMANDS,
            stored=_always),
    Setting("fmax", "spectrum", "number", 0.5, "spectrum views reach ±fmax", "cycles/px",
            low=0.0, high=1e3, open_low=True, commands=SCENE_COMMANDS,
            slider=(0.01, 1.0, True), stored=_always, unused=_not_spectral),
    Setting("spectrum_window", "spectrum", "integer", 1, "spectral sums over (2M+1)² cells",
            low=0, high=16, metavar="M", commands=SCENE_COMMANDS, stored=_always,
            unused=_views("noise-spectrum", "panels")),
    Setting("spectrum_scale", "spectrum", "choice", "linear", "display of spectra",
            choices=("linear", "log"), commands=SCENE_COMMANDS, stored=_always,
            unused=_not_spectral),
    Setting("taper", "spectrum", "choice", "none", "periodogram data window (hann: less "
            "'+'-shaped leakage from the image's edges)", choices=("none", "hann"),
            commands=SCENE_COMMANDS, stored=_differs("taper"), unused=_views("periodogram")),
    # what a pixel shows of the complex sum (docs/spec.md §10)
    Setting("signal", "signal", "choice", "value", "what a pixel shows of the complex sum "
            "(value: the noise itself, its real part)", choices=SIGNALS,
            unused=_signal_in_mesh, stored=_differs("signal")),
    Setting("profile", "signal", "choice", "sine", "phasor: the phase's periodic profile",
            choices=PROFILES, unused=_not_phasor, stored=_differs("profile")),
    Setting("duty", "signal", "number", 0.5, "phasor square: fraction of a period at 1",
            valid="(0, 1)", metavar="D", unused=_not_square, stored=_differs("duty")),
    # the generator and Blender's node inputs (docs/spec.md §11)
    Setting("generator", "generator", "choice", "l09", "l09 (Lagae et al. 2009) or blender "
            "(Blender's Gabor Texture node; noise space = its Vector input; --omega0 its "
            "orientation)", choices=GENERATORS, stored=_differs("generator")),
    Setting("blender_scale", "generator", "number", 5.0, "blender: the node's Scale",
            low=-1e6, high=1e6, metavar="S", unused=_not_blender),
    Setting("blender_frequency", "generator", "number", 2.0, "blender: the node's Frequency",
            low=0.0, high=1e4, metavar="F", unused=_not_blender),
    Setting("blender_anisotropy", "generator", "number", 1.0, "blender: the node's Anisotropy",
            low=0.0, high=1.0, metavar="A", unused=_not_blender),
    # the mesh views (docs/spec.md §13)
    Setting("mesh", "mesh", "text", None, "--view mesh, mesh-uv (--bake-uv): an OBJ, PLY, STL, "
            "glTF or GLB file, or sphere, torus, plane, knot", metavar="FILE|NAME",
            commands=SCENE_COMMANDS, unused=_not_mesh, stored=_mesh_view),
    Setting("surface_noise", "mesh", "choice", "surface", "mesh views: surface (setup-free "
            "surface noise) or solid (solid noise sliced by the tangent plane)",
            choices=SURFACE_NOISES, metavar="KIND", commands=SCENE_COMMANDS, unused=_not_mesh,
            stored=_mesh_view),
    Setting("surface_fade", "mesh", "number", 0.0, "mesh views, surface noise: where the "
            "projection of the kernels' direction onto the tangent plane is shorter than this "
            "share of it, each kernel's direction fades toward its own random one (isotropic "
            "at the singular points, where the direction meets the normal: no pinch; the "
            "variance unchanged); 0: off", low=0.0, high=1.0, metavar="S",
            commands=SCENE_COMMANDS, unused=_not_surface_noise, slider=(0.0, 1.0, False),
            stored=_differs("surface_fade")),
    Setting("mesh_scale", "mesh", "number", 100.0, "mesh views: noise px per mesh unit",
            low=0.0, high=1e6, open_low=True, metavar="PX", commands=SCENE_COMMANDS,
            unused=_not_mesh, slider=(1.0, 1e4, True), stored=_mesh_view),
    Setting("distance", "mesh", "number", 3.0, "mesh view: the camera's distance in bounding "
            "radii (--yaw is its azimuth, --pitch its elevation, --fov its field of view)",
            low=1.0, high=1e4, open_low=True, metavar="D", commands=SCENE_COMMANDS,
            unused=_not_mesh, slider=(1.05, 50.0, True), stored=_mesh_view),
    Setting("shading", "mesh", "switch", True, "mesh view: Lambert shading of the noise albedo",
            commands=SCENE_COMMANDS, unused=_not_mesh, negatable=True, stored=_mesh_view),
    # solid noise (docs/spec.md §12)
    Setting("dim", "solid", "integer", 2, "2: 2-D noise; 3: solid noise, the views show the "
            "slice z = --z", low=2, high=3, unused=_solid_in_mesh,
            stored=lambda scene: scene.dim == 3),
    Setting("z", "solid", "number", 0.0, "dim 3: the slice's height", "noise px", metavar="Z",
            unused=_not_solid, stored=lambda scene: scene.dim == 3),
    Setting("direction", "solid", "text", None, "anisotropic at dim 3 or in the mesh views: "
            "the kernels' direction, normalised", valid="not 0", shown="cos ω0, sin ω0, 0",
            metavar="X,Y,Z", unused=_not_directed, stored=_directed),
    Setting("elevation_min", "solid", "number", -HALF_PI, "dim 3, band-limited: lowest "
            "elevation (the azimuth is --omega-min … --omega-max)", "rad",
            low=-HALF_PI, high=HALF_PI, valid="−π/2 … elevation-max", shown="−π/2",
            metavar="RAD", unused=_not_solid_band, stored=_solid_band),
    Setting("elevation_max", "solid", "number", HALF_PI, "dim 3, band-limited: highest "
            "elevation", "rad", low=-HALF_PI, high=HALF_PI, valid="elevation-min … π/2",
            shown="π/2", metavar="RAD",
            unused=_not_solid_band, stored=_solid_band),
)

BY_KEY: dict[str, Setting] = {setting.key: setting for setting in SETTINGS}


def keys(*groups: str) -> tuple[str, ...]:
    """The keys of the settings in `groups` (all settings without), in the table's order."""
    return tuple(s.key for s in SETTINGS if not groups or s.group in groups)


def of_command(command: str) -> tuple[Setting, ...]:
    """The settings whose flags `command` takes, in the table's order."""
    return tuple(s for s in SETTINGS if command in s.commands)
