"""Writing files safely: check the target, reserve a temporary file in the target's folder
before the work starts, write it, fsync it, rename it over the target and fsync the folder.
A failed or interrupted write (Ctrl-C, SIGTERM, SIGHUP, a full disk) leaves nothing behind
and never clobbers an existing file. Imports nothing of the project but the core's checks.

Temporary files are named ``.gabor-HOST-PID-N.EXT``: HOST is 8 hex digits of the CRC-32 of
the host name, PID the writing process, N a counter, EXT the target's extension (OpenImageIO picks
the format by it). A new reservation in a folder removes the temporary files of this host
whose process is gone (what a SIGKILL left): regular files, and the suffix-less folders a
folder target is built in, of this user only (never through a symbolic link), so another
user's names in a shared folder are never touched and any other entry or an undeletable one
of that name is skipped; another host's files are never touched. Only regular files (or a
symbolic link to one: the link is replaced, the file it named stays) are replaced.
"""

from __future__ import annotations

import errno
import fcntl
import functools
import itertools
import os
import re
import stat
import struct

from ..core.critical import deferred
from ..core.model.checks import ParamError, quoted


@functools.cache
def host() -> str:
    """8 hex digits naming this host: the 32-bit FNV-1a hash of its name, on first use (in
    Python, so that a write loads neither zlib nor hashlib's OpenSSL; docs/spec.md §14)."""
    tag = 0x811C9DC5  # FNV-1a's offset basis
    for byte in os.uname().nodename.encode():  # nodename = gethostname()
        tag = (tag ^ byte) * 0x01000193 & 0xFFFFFFFF  # × FNV's prime, mod 2³²
    return f"{tag:08x}"


PREFIX = ".gabor-"  # every temporary file's name begins so


@functools.cache
def temporary_name() -> re.Pattern:
    """A temporary file's name: PREFIX, host, writing process, counter, the target's suffix
    (compiled on first use: only a folder holding such names needs it)."""
    return re.compile(re.escape(PREFIX) + r"([0-9a-f]{8})-(\d+)-\d+(\.[^.]*)?")


NAME_MAX = 255  # bytes of one file name on Linux file systems
FS_IOC_GETFLAGS = 0x80086601
FS_IMMUTABLE_FL, FS_APPEND_FL = 0x10, 0x20
_counter = itertools.count()
_unfinished: set[str] = set()  # temporary files made and neither renamed nor removed yet


class WriteError(OSError):
    """A write that failed after the target was checked; the message is the whole line."""

    def __str__(self) -> str:
        return self.strerror or super().__str__()


def reason(error: OSError) -> str:
    """An OSError's cause in lower case, e.g. 'no space left on device'."""
    text = error.strerror or str(error)
    return text[:1].lower() + text[1:]


def folder_of(path) -> str:
    """The folder of file `path` (str or os.PathLike): '.' for a bare name."""
    return os.path.dirname(os.fspath(path)) or "."


def check_target(path, flag: str = "out"):
    """ParamError (naming `flag`) unless `path` (str or os.PathLike) can be replaced: its
    folder exists and is writable, `path` is no folder, its name fits the file system, and
    it is not immutable or append-only (chattr +i / +a). Call before the work that produces
    the file."""
    path = os.fspath(path)
    folder, name = folder_of(path), os.path.basename(path)
    if len(os.fsencode(name)) > NAME_MAX:
        raise ParamError(flag, f"file name too long ({len(os.fsencode(name))} bytes, "
                               f"at most {NAME_MAX})")
    if not os.path.isdir(folder):
        raise ParamError(flag, f"folder {quoted(folder)} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ParamError(flag, f"folder {quoted(folder)} is not writable")
    if os.path.isdir(path):
        raise ParamError(flag, f"{quoted(path)} is a folder")
    if os.path.exists(path) and not os.path.isfile(path):  # isfile follows a symbolic link
        raise ParamError(flag, f"{quoted(path)} is not a regular file (a device, a FIFO, a "
                               "socket, or a link to one): only files are replaced")
    for checked, what in ((folder, "folder"), (path, "file")):
        if _inode_flags(checked) & (FS_IMMUTABLE_FL | FS_APPEND_FL):
            raise ParamError(flag, f"the {what} {quoted(checked)} is immutable or "
                                   "append-only (lsattr shows i or a): it cannot be replaced")


def _inode_flags(path: str) -> int:
    """The inode flags of `path` (FS_IOC_GETFLAGS), 0 where the file system has none."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_NOFOLLOW)
    except OSError:
        return 0
    try:
        return struct.unpack("i", fcntl.ioctl(fd, FS_IOC_GETFLAGS, b"\0" * 4))[0]
    except OSError:
        return 0
    finally:
        os.close(fd)


def remove_stale(folder: str):
    """Remove this host's temporary files in `folder` whose writing process is gone: regular
    files, and write_folder's suffix-less temporary folders, owned by this user only (lstat:
    a symbolic link is never followed); what cannot be removed is left, never an error."""
    try:
        names = os.listdir(folder)
    except OSError:
        return
    for name in names:
        match = name.startswith(PREFIX) and temporary_name().fullmatch(name)
        if match and match.group(1) == host() and not _alive(int(match.group(2))):
            path = os.path.join(folder, name)
            try:
                info = os.lstat(path)
            except OSError:
                continue
            if info.st_uid != os.geteuid():
                continue
            if stat.S_ISREG(info.st_mode):
                _remove(path)
            elif stat.S_ISDIR(info.st_mode) and match.group(3) is None:  # write_folder's
                _remove_tree(path)


def _remove(path: str):
    """Remove file `path` (or a folder target's temporary folder) if it is there; what cannot
    be removed stays."""
    try:
        os.unlink(path)
    except IsADirectoryError:
        _remove_tree(path)
    except OSError:
        pass


def _remove_tree(path: str):
    """Remove folder `path` and what it holds, following no symbolic link (shutil.rmtree's
    file-descriptor walk); what cannot be removed stays."""
    import shutil

    shutil.rmtree(path, ignore_errors=True)


RENAME_EXCHANGE = 2  # renameat2's flag: swap two paths atomically (Linux ≥ 3.15)


def _exchange(first: str, second: str) -> bool:
    """Swap the entries `first` and `second` in one step; False where the kernel or the file
    system cannot (then nothing changed). OSError on any other failure."""
    import ctypes

    libc = ctypes.CDLL(None, use_errno=True)
    renameat2 = getattr(libc, "renameat2", None)
    if renameat2 is None:
        return False
    AT_FDCWD = -100
    if renameat2(AT_FDCWD, os.fsencode(first), AT_FDCWD, os.fsencode(second),
                 RENAME_EXCHANGE) == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.EINVAL, errno.ENOSYS, errno.EOPNOTSUPP):
        return False
    raise OSError(code, os.strerror(code), second)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):
        return True
    return True


class Reservation:
    """A temporary file in the target's folder, made before the work: ``commit`` renames it
    over the target, leaving the context without a commit removes it.

    ParamError (naming `flag`) where the target cannot be replaced or the file cannot be made.
    """

    def __init__(self, path, flag: str = "out"):
        self.path = os.fspath(path)  # str, as is self.temporary
        check_target(self.path, flag)
        folder = folder_of(self.path)
        remove_stale(folder)
        name = f"{PREFIX}{host()}-{os.getpid()}-{next(_counter)}{os.path.splitext(self.path)[1]}"
        self.temporary = os.path.join(folder, name)
        self.committed = False
        try:
            with deferred():  # made and recorded together: remove_unfinished finds it
                os.close(os.open(self.temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
                _unfinished.add(self.temporary)
        except OSError as error:
            raise ParamError(flag, f"cannot create a file in {quoted(folder)}: "
                                   f"{reason(error)}") from None

    def __enter__(self) -> Reservation:
        return self

    def __exit__(self, *exc):
        if not self.committed:
            _remove(self.temporary)
        _unfinished.discard(self.temporary)
        return False

    def commit(self):
        """fsync the temporary file, rename it over the target, fsync the folder."""
        try:
            _fsync(self.temporary, os.O_RDONLY)
            with deferred():  # renamed and recorded so together
                os.replace(self.temporary, self.path)
                self.committed = True
                _unfinished.discard(self.temporary)
            _fsync(folder_of(self.path), os.O_RDONLY | os.O_DIRECTORY)
        except OSError as error:
            raise WriteError(error.errno, f"cannot write {quoted(self.path)}: "
                                          f"{reason(error)}") from None


def remove_unfinished():
    """Remove every temporary file of this process not renamed yet: the command's last act,
    for one a stop signal left between its creation and its ``with`` block."""
    for path in list(_unfinished):
        _remove(path)
        _unfinished.discard(path)


def _fsync(path: str, mode: int):
    fd = os.open(path, mode)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write_atomically(path, write, flag: str = "out"):
    """Call ``write(temporary_path)`` on a fresh Reservation of `path`, then commit it.

    `write` raises OSError on failure; its cause becomes a WriteError naming `path`.
    """
    with Reservation(path, flag) as reservation:
        write_into(reservation, write)


def write_into(reservation: Reservation, write):
    """Call ``write(reservation.temporary)``, then commit (WriteError on any failure)."""
    try:
        write(reservation.temporary)
    except WriteError:
        raise
    except OSError as error:
        raise WriteError(error.errno or errno.EIO, f"cannot write "
                         f"{quoted(reservation.path)}: {reason(error)}") from None
    reservation.commit()


def write_text(path, text: str, flag: str = "out"):
    """Write `text` to `path` atomically, after checking the target (ParamError naming `flag`)."""
    def write(temporary: str):
        with open(temporary, "w") as file:
            file.write(text)

    write_atomically(path, write, flag)


def write_folder(path, files: dict, flag: str = "out"):
    """Write the folder `path` holding `files` (relative name → text; names may hold one
    level of sub-folders) all or nothing: into a temporary folder beside it, each file
    fsynced, then renamed into place. An existing folder `path` is replaced (moved aside
    under a temporary name, then removed; put back where the rename fails); an existing
    file `path` is a ParamError naming `flag`, as is a folder that cannot be written.

    An existing folder is swapped with the new one in one step (renameat2 RENAME_EXCHANGE),
    so that the temporary name holds only a half-built new folder or, after the swap, the old
    one: a SIGKILL at any instant leaves the target whole and debris the stale cleanup may
    remove. Where the file system cannot swap, the old folder is moved aside first under a
    name with the suffix ``.aside``, which the cleanup never removes (a kill between the two
    renames leaves the old folder only there)."""
    path = os.fspath(path).rstrip("/") or "/"
    parent = folder_of(path)
    if os.path.exists(path) and not os.path.isdir(path):
        raise ParamError(flag, f"{quoted(path)} is a file: this target writes a folder")
    if not os.path.isdir(parent):
        raise ParamError(flag, f"folder {quoted(parent)} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ParamError(flag, f"folder {quoted(parent)} is not writable")
    remove_stale(parent)
    stem = f"{PREFIX}{host()}-{os.getpid()}-"
    temporary = os.path.join(parent, f"{stem}{next(_counter)}")
    aside = os.path.join(parent, f"{stem}{next(_counter)}.aside")
    try:
        os.mkdir(temporary)
        for name, text in files.items():
            target = os.path.join(temporary, name)
            os.makedirs(os.path.dirname(target), exist_ok=True)
            with open(target, "w") as file:
                file.write(text)
            _fsync(target, os.O_RDONLY)
        for folder in sorted({os.path.dirname(os.path.join(temporary, n)) for n in files}):
            _fsync(folder, os.O_RDONLY | os.O_DIRECTORY)
        replacing = os.path.isdir(path)
        if replacing and _exchange(temporary, path):
            _fsync(parent, os.O_RDONLY | os.O_DIRECTORY)
            return  # the old folder, now under the temporary name, goes in `finally`
        if replacing:
            os.rename(path, aside)
        try:
            os.rename(temporary, path)
        except OSError:
            if replacing:
                os.rename(aside, path)
            raise
        _fsync(parent, os.O_RDONLY | os.O_DIRECTORY)
    except OSError as error:
        raise WriteError(error.errno or errno.EIO, f"cannot write {quoted(path)}: "
                                                   f"{reason(error)}") from None
    finally:
        _remove(temporary)
        _remove(aside)
