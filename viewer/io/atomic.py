"""Writing files safely: check the target first, then write a temporary file in the target's
folder and rename it over the target. A failed or interrupted write (Ctrl-C too) leaves
nothing behind and never clobbers an existing file. Imports nothing of the project but the
core's ParamError.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from ..core.checks import ParamError


def check_target(path: Path, flag: str = "out"):
    """ParamError (naming `flag`) unless `path`'s folder exists and is writable and `path`
    is not a folder. Call before the work that produces the file."""
    folder = Path(path).parent
    if not folder.is_dir():
        raise ParamError(flag, f"folder {str(folder)!r} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ParamError(flag, f"folder {str(folder)!r} is not writable")
    if Path(path).is_dir():
        raise ParamError(flag, f"{str(path)!r} is a folder")


def write_atomically(path: Path, write):
    """Call ``write(temporary_path)``, then rename the temporary file to `path`.

    The temporary file keeps `path`'s suffix (OpenImageIO picks the format by it) and gets
    the usual mode (0666 less the umask) rather than mkstemp's 0600.
    """
    path = Path(path)
    fd, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=f".tmp{path.suffix}",
                                     dir=path.parent)
    os.close(fd)
    try:
        os.chmod(temporary, 0o666 & ~_umask())
        write(Path(temporary))
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_text(path, text: str, flag: str = "out"):
    """Write `text` to `path` atomically, after checking the target (ParamError naming `flag`)."""
    check_target(Path(path), flag)
    write_atomically(Path(path), lambda temporary: temporary.write_text(text))
