"""Image files through OpenImageIO: PNG (8/16-bit grey or RGB), EXR and TIFF (float32).

Every file carries its scene as the JSON string attribute ``gabor:params`` so that
``read_scene`` reproduces it. Writes are atomic: a temporary file in the target folder is
renamed over the target only once complete, so a failed or interrupted write leaves nothing
behind and never clobbers an existing file. OpenImageIO's PNG writer reports a failed write
only through ``geterror()`` (its calls still return True): every call is checked there, and
the cause is found by writing to the file directly (e.g. 'no space left on device').
"""

from __future__ import annotations

import contextlib
import json
import os
import sys

import numpy as np

from .. import __version__
from ..core.critical import deferred
from ..core.model.checks import ParamError, integer, quoted, parse_json
from ..core.model.frozen import Frozen, frozen
from ..core.model.scene import Scene
from .atomic import Reservation, check_target, write_atomically, write_into


def openimageio():
    """The OpenImageIO module, imported where a file is first written or read (docs/spec.md
    §14: a command that writes no image never loads it)."""
    module = sys.modules.get("OpenImageIO")
    if module is None:
        with deferred():  # its initialisation (nanobind's enums) must not be unwound half-way
            import OpenImageIO as module
    return module

INTEGER_FORMATS = {".png": "png"}
FLOAT_FORMATS = {".exr": "exr", ".tif": "tiff", ".tiff": "tiff"}
BIT_DEPTHS = {8: "uint8", 16: "uint16"}
METADATA_KEY = "gabor:params"
REPORTED_BY_GETERROR = ("png",)  # writers whose calls return True even when a write failed
PNG_END = b"\0\0\0\0IEND\xaeB`\x82"  # the empty IEND chunk and its CRC close every PNG
SOFTWARE = f"gabor-viewer {__version__}"
# The layout of the gabor:params record; files without a "format" key are format 1 (before
# it was written) and read as before. A reader refuses a format newer than its own.
METADATA_FORMAT = 2


@frozen
class Output(Frozen):
    """Where and how a scene is written: the file (given as str or os.PathLike, kept as
    str), raw or display values, PNG bit depth, and the backend that rendered it (``"gl"``,
    ``"numpy"``; None = unknown, e.g. viewer.save), and for a tile of a UDIM set its
    place, e.g. ``"1002 of 2x2"`` (in the record's ``udim`` and the ``gabor:udim``
    attribute)."""

    path: str
    raw: bool = False
    bit_depth: int = 8
    backend: str | None = None
    udim: str | None = None

    def __post_init__(self):
        object.__setattr__(self, "path", os.fspath(self.path))
        suffix = self.suffix
        if suffix not in INTEGER_FORMATS and suffix not in FLOAT_FORMATS:
            raise ParamError("out", f"unknown file extension {quoted(extension(self.path))}: "
                                    "use .png, .exr, .tif or .tiff")
        if self.bit_depth not in BIT_DEPTHS:
            raise ParamError("bit-depth", f"must be 8 or 16, got {quoted(self.bit_depth)}")
        if self.raw and suffix in INTEGER_FORMATS:
            raise ParamError("raw", "raw values need a float format: use .exr, .tif or .tiff")

    @property
    def suffix(self) -> str:
        """The file's extension in lower case: the format (``.png``, ``.exr``, …)."""
        return extension(self.path).lower()

    @property
    def is_float(self) -> bool:
        return self.suffix in FLOAT_FORMATS

    def check_writable(self, flag: str = "out"):
        """ParamError (naming `flag`) unless the target folder exists and is writable.

        Call before rendering.
        """
        check_target(self.path, flag)


def extension(path) -> str:
    """The extension of file `path`, as given (``.PNG``), '' for none."""
    return os.path.splitext(path)[1]


def metadata(scene: Scene, output: Output) -> str:
    """The ``gabor:params`` JSON: its format, scene, value kind, bit depth, backend and
    program version."""
    record = {"format": METADATA_FORMAT, "version": __version__, "scene": scene.to_dict(),
              "raw": output.raw, "bit_depth": output.bit_depth, "backend": output.backend}
    if output.udim:
        record["udim"] = output.udim
    return json.dumps(record, sort_keys=True)


def write(output: Output, pixels: np.ndarray, scene: Scene):
    """Write `pixels` (float32, H×W or H×W×3 RGB, row 0 = top; display values unless raw)
    atomically."""
    write_bands(output, scene, pixels.shape, [(0, pixels)])


def write_bands(output: Output, scene: Scene, shape: tuple, bands,
                reservation: Reservation | None = None):
    """Write an image band by band, atomically: memory for one band, whatever the size.

    `shape` is the whole image's (H, W), or (H, W, 3) for RGB; `bands` yields ``(top, rows)``
    in order from the top, rows float32 of shape (h, W) or (h, W, 3) (display values unless
    raw). The caller reserves the target first (a Reservation of output.path, made before
    rendering), or checks it (Output.check_writable).
    """
    height, width = shape[:2]
    spec = _spec(output, scene, width, height, shape[2] if len(shape) == 3 else 1)
    if reservation is None:
        _write_atomic(output.path, spec, bands)
    else:
        write_into(reservation, lambda temporary: _write_oiio(temporary, spec, bands))


def write_picture(path, pixels: np.ndarray, flag: str = "screenshot"):
    """Write an 8-bit RGB picture (H×W×3 uint8, row 0 = top) atomically: a window screenshot
    (or a fit's panels, its baseline). It carries no scene, only the ``Software`` attribute.
    `flag` names the option in errors.
    """
    path = os.fspath(path)
    if extension(path).lower() != ".png":
        raise ParamError(flag, f"expected a .png file, got {quoted(path)}")
    Output(path).check_writable(flag)
    height, width, channels = pixels.shape
    spec = openimageio().ImageSpec(width, height, channels, "uint8")
    spec.attribute("Software", SOFTWARE)
    _write_atomic(path, spec, [(0, pixels)])


def write_texton(path, pixels: np.ndarray, notes: dict, flag: str = "texton-out"):
    """Write a design's texton (H×W or H×W×3 floats, row 0 = top) atomically as a float EXR,
    `notes` (what it is, its normalisation) as JSON in ``gabor:texton``."""
    path = os.fspath(path)
    if extension(path).lower() != ".exr":
        raise ParamError(flag, f"expected a .exr file, got {quoted(path)}")
    Output(path).check_writable(flag)
    pixels = np.asarray(pixels, np.float32)
    channels = 1 if pixels.ndim == 2 else pixels.shape[2]
    spec = openimageio().ImageSpec(pixels.shape[1], pixels.shape[0], channels, "float")
    spec.attribute("gabor:texton", json.dumps(notes, sort_keys=True))
    spec.attribute("compression", "none")
    spec.attribute("oiio:ColorSpace", "srgb_rec709_scene")  # display values, as a render's
    spec.attribute("chromaticities", openimageio().TypeDesc("float[8]"), REC709)
    spec.attribute("Software", SOFTWARE)
    spec.attribute("DateTime", "")
    _write_atomic(path, spec, [(0, pixels)])


def _write_atomic(path: str, spec, bands):
    """Write bands of pixels through a temporary file in the target folder, then rename."""
    write_atomically(path, lambda temporary: _write_oiio(temporary, spec, bands))


def _spec(output: Output, scene: Scene, width: int, height: int, channels: int = 1):
    pixel_type = "float" if output.is_float else BIT_DEPTHS[output.bit_depth]
    spec = openimageio().ImageSpec(width, height, channels, pixel_type)
    record = metadata(scene, output)
    spec.attribute(METADATA_KEY, record)
    if output.udim:
        spec.attribute("gabor:udim", output.udim)
    if output.suffix in (".tif", ".tiff"):
        spec.attribute("ImageDescription", record)  # TIFF keeps no custom attributes
    if output.suffix == ".exr":  # float noise does not compress: ZIP would cost time
        spec.attribute("compression", "none")  # and save next to nothing (spec §4)
    if output.is_float:  # the colour space, as OpenImageIO's readers (and OCIO) name it
        spec.attribute("oiio:ColorSpace", colour_space(output))
        if output.suffix == ".exr":
            spec.attribute("chromaticities", openimageio().TypeDesc("float[8]"), REC709)
    spec.attribute("Software", SOFTWARE)
    spec.attribute("DateTime", "")  # no timestamp: the same render gives the same bytes
    return spec


def colour_space(output: Output) -> str:
    """The colour space a float file declares (docs/spec.md §4 Colour): ``data`` for raw
    values (no colour management), else ``srgb_rec709_scene`` (OpenImageIO's name for
    sRGB-encoded Rec.709: the display codes of the PNG, as numbers in [0, 1]). PNGs carry
    OpenImageIO's sRGB chunks as they always have."""
    return "data" if output.raw else "srgb_rec709_scene"


REC709 = (0.64, 0.33, 0.30, 0.60, 0.15, 0.06, 0.3127, 0.3290)  # primaries r, g, b and D65


def _write_oiio(path: str, spec, bands):
    """Write through OpenImageIO; OSError with the cause unless every call succeeded and
    the file is complete (see _check_room)."""
    with quiet_stderr():
        image = openimageio().ImageOutput.create(path)
        if image is None or not image.open(path, spec):
            raise _failure(path, openimageio().geterror())
        try:
            for top, rows in bands:  # OpenImageIO wants H×W×C: a 2-D array is written as garbage
                pixels = np.ascontiguousarray(rows if rows.ndim == 3 else rows[:, :, None])
                if not image.write_scanlines(top, top + len(rows), 0, pixels) or _failed(image):
                    raise _failure(path, image.geterror())
        finally:
            closed = image.close()
        if not closed or _failed(image):
            raise _failure(path, image.geterror())
    if extension(path).lower() == ".png" and not _complete_png(path):
        raise _failure(path, "the PNG file came out incomplete")
    _check_room(path)


def _failed(image) -> bool:
    """Whether a writer that reports only through geterror() (PNG) holds an error. (The TIFF
    writer records a harmless Exif complaint there, and reports real failures by value.)"""
    return image.format_name() in REPORTED_BY_GETERROR and image.has_error


def _complete_png(path: str) -> bool:
    """Whether the file ends with PNG's IEND chunk: the PNG writer loses a failed final
    flush (a full disk) without a word, leaving a short or empty file."""
    with open(path, "rb") as file:
        file.seek(0, os.SEEK_END)
        if file.tell() < len(PNG_END):
            return False
        file.seek(-len(PNG_END), os.SEEK_END)
        return file.read() == PNG_END


def _check_room(path: str):
    """OSError unless one more byte fits at the end of the file (then taken back).

    The image libraries may drop a failed last write (libtiff, OpenEXR at close): where the
    file system refuses even one more byte (no space left, the file size limit), the
    library's last bytes may have been refused too, so the file is not trusted.
    """
    fd = os.open(path, os.O_WRONLY)
    try:
        end = os.lseek(fd, 0, os.SEEK_END)
        os.write(fd, b"\0")
        os.ftruncate(fd, end)
    finally:
        os.close(fd)


def _failure(path: str, message: str) -> OSError:
    """The OSError of a failed write: the file system's own cause where one more byte does
    not fit (no space, file too large), else OpenImageIO's `message`."""
    try:
        _check_room(path)
    except OSError as error:
        return OSError(error.errno, error.strerror)
    return OSError(" ".join(message.split())[:300] or "the image library reported an error")


@contextlib.contextmanager
def quiet_stderr():
    """Keep libpng's own warning lines (printed to file descriptor 2) off the terminal: the
    errors reach the caller through OpenImageIO instead."""
    try:
        saved = os.dup(2)
    except OSError:
        yield
        return
    sink = os.open(os.devnull, os.O_WRONLY)
    os.dup2(sink, 2)
    try:
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(sink)


def read(path) -> tuple[np.ndarray, dict | None]:
    """Pixels (float32, H×W×C) and the parsed ``gabor:params`` of an image (None if absent)."""
    path = os.fspath(path)
    with quiet_stderr():
        image = openimageio().ImageInput.open(path)
        if image is None:
            raise OSError(f"cannot read {quoted(path)}: {_library_says(openimageio().geterror())}")
        try:
            pixels = image.read_image(format="float")
            spec = image.spec()
            text = spec.get_string_attribute(METADATA_KEY) or _json_description(spec)
        finally:
            image.close()
    if pixels is None:
        raise OSError(f"cannot read {quoted(path)}: "
                      f"{_library_says(openimageio().geterror()) or 'truncated or damaged'}")
    try:
        return pixels, (parse_json(text) if text else None)
    except RecursionError:
        raise ValueError("gabor:params is nested too deeply") from None


def _library_says(text: str) -> str:
    """OpenImageIO's message (it may span lines and repeat itself) as one line of at most
    LIBRARY_MAX characters."""
    text = " ".join(text.split())
    return text if len(text) <= LIBRARY_MAX else text[:LIBRARY_MAX - 1] + "…"


LIBRARY_MAX = 120  # characters of a library's message an error line carries


def _json_description(spec) -> str:
    """A TIFF's ImageDescription if it holds our JSON record, else ''."""
    text = spec.get_string_attribute("ImageDescription")
    return text if text.startswith("{") and '"scene"' in text else ""


def read_metadata(path) -> tuple[Scene, dict]:
    """The scene and output settings (raw, bit_depth, backend: None where the file does not
    say) stored in an image, or ParamError."""
    path = os.fspath(path)
    name = quoted(path)
    if not os.path.exists(path):
        raise ParamError("params-from", f"no such file {name}")
    if not os.path.isfile(path):
        raise ParamError("params-from", f"{name} is not a regular file (an image made by gabor)")
    if extension(path).lower() == ".png" and not _complete_png(path):
        raise ParamError("params-from", f"{name} is damaged: it does not end with PNG's IEND "
                                        "chunk (cut short?)")
    try:
        _, record = read(path)
    except OSError as error:  # its message names the file
        raise ParamError("params-from", _short(error)) from None
    except ValueError as error:
        raise ParamError("params-from", f"cannot read {name}: {_short(error)}") from None
    if not isinstance(record, dict) or not record:
        raise ParamError("params-from", f"{name} carries no gabor:params metadata")
    check_format(record.get("format", 1), name)
    try:
        missing = {"params", "width", "height", "center", "zoom", "view"} - set(record["scene"])
        if missing:
            raise KeyError(", ".join(sorted(missing)))
        scene = Scene.from_dict(record["scene"])
        stored = {"raw": bool(record.get("raw", False)),
                  "bit_depth": integer("bit_depth", record.get("bit_depth", 8), 8, 16),
                  "backend": _stored_backend(record.get("backend"))}
    except (ParamError, KeyError, TypeError, ValueError, AttributeError, OverflowError,
            RecursionError) as error:
        raise ParamError("params-from", f"malformed gabor:params in {name} "
                                        f"({_short(error)})") from None
    return scene, stored


def check_format(value, name: str):
    """ParamError (--params-from) unless `value` is a metadata format this version reads,
    1 … METADATA_FORMAT."""
    if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= METADATA_FORMAT:
        raise ParamError("params-from", f"{name} has metadata format {str(value)[:20]}: this "
                                        f"gabor reads formats 1 … {METADATA_FORMAT} (a newer "
                                        "gabor wrote it?)")


def _stored_backend(name) -> str | None:
    """A record's backend: ``"gl"``, ``"numpy"`` or None (not stored: files before it was)."""
    if name not in (None, "gl", "numpy"):
        raise ValueError(f"backend {name!r} is not gl or numpy")
    return name


def _short(error: Exception) -> str:
    """An error's message on one line, at most a few hundred characters."""
    text = " ".join(str(error).split())
    return text if len(text) <= 300 else text[:299] + "…"
def read_exemplar(path) -> np.ndarray:
    """The pixels of any image OpenImageIO reads, float32 H×W×C in the file's units (8- and
    16-bit files in [0, 1]); ParamError (--exemplar) if it is missing or not an image."""
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise ParamError("exemplar", f"no such file {quoted(path)}")
    try:
        pixels, _ = read(path)
    except OSError as error:  # its message names the file
        raise ParamError("exemplar", f"{_short(error)} (not an image?)") from None
    except (ValueError, RuntimeError) as error:
        raise ParamError("exemplar", f"cannot read {quoted(path)} as an image "
                                     f"({_short(error)})") from None
    return pixels
