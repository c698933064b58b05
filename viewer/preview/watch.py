"""Hot reload for the preview window: watch the shader files, rebuild the programs they make
when they change, and keep the last good programs while a change does not compile.

A user shader is first tried in a child process (viewer.gl.trial: memory and wall-time
limits) and built in the window only once it passed: the window keeps drawing meanwhile, and
a shader that would stall llvmpipe for minutes never reaches the window's context."""

from __future__ import annotations

import time
import zlib
from dataclasses import dataclass, field
from pathlib import Path

from ..gl import shaders
from ..gl.meshpass import MeshPass
from ..gl.renderer import GLRenderer
from ..gl.shaders import ShaderError
from ..gl.trial import Trial
from ..gl.usershader import UserShader
from ..pipeline.glbackend import GLBackend

POLL_INTERVAL = 0.2  # seconds between looks at the files
SHADER_SUFFIXES = (".glsl", ".frag", ".vert", ".comp")


def _stamp(path: Path) -> int | None:
    """A checksum of the file's contents, or None while it is missing or unreadable."""
    try:
        return zlib.crc32(path.read_bytes())
    except OSError:
        return None


class Watcher:
    """Notices changed contents of a set of files, looking at most every `interval` seconds.

    Contents rather than modification times: a save within the file system's time resolution
    is still seen, and touching a file without changing it does not trigger a rebuild.
    """

    def __init__(self, paths=(), interval: float = POLL_INTERVAL, clock=time.monotonic):
        self.interval, self.clock = interval, clock
        self.stamps: dict[Path, int | None] = {}
        self.next_poll = 0.0
        self.watch(paths)

    def watch(self, paths):
        """Watch exactly `paths` from now on; files already watched keep their last stamp."""
        paths = [Path(p) for p in paths]
        self.stamps = {p: self.stamps[p] if p in self.stamps else _stamp(p) for p in paths}

    def poll(self) -> list[Path]:
        """The files whose contents changed since the last look (none before `interval`)."""
        now = self.clock()
        if now < self.next_poll:
            return []
        self.next_poll = now + self.interval
        changed = []
        for path, old in self.stamps.items():
            new = _stamp(path)
            if new != old:
                self.stamps[path] = new
                changed.append(path)
        return changed


@dataclass
class Reload:
    """What one rebuild did.

    Attributes
    ----------
    changed : list of Path
        The files whose change triggered it.
    rebuilt : list of str
        The programs that now run the new code (``previewer``, ``user``).
    errors : dict
        Program name → compile error (file:line) for those still on their last good build.
    seconds : float
        Time from the newest change on disk to the end of the rebuild.
    """

    changed: list
    rebuilt: list = field(default_factory=list)
    errors: dict = field(default_factory=dict)
    seconds: float = 0.0

    @property
    def ok(self) -> bool:
        return not self.errors


class Programs:
    """The window's programs: the previewer's GLRenderer and, optionally, a user shader.

    `generations` counts the successful builds of each (``previewer``, ``user``), so that
    images made by an older build can be told apart. `errors` holds the current compile
    error of each program still on its last good build (or, for a user shader that never
    compiled, on none: `user` is then None).
    """

    def __init__(self, ctx, user_path: Path | None = None, interval: float = POLL_INTERVAL,
                 fast_path: str = "auto", cancelled=lambda: False):
        self.ctx, self.fast_path = ctx, fast_path
        self.user_path = Path(user_path) if user_path else None
        # the installed shaders must compile at start, both paths of the noise (eager)
        self.renderer = GLRenderer(ctx=ctx, fast_path=fast_path, eager=True)
        self._backend = None
        self.user, self.errors = None, {}
        self.generations = {"previewer": 0, "user": 0}
        self.trial: tuple[Trial, Reload, float] | None = None  # a changed user shader on trial
        if self.user_path and self._passes(Trial(self.user_path).wait(cancelled)):
            self._build("user")
        self.watcher = Watcher(self._watched(), interval)

    @property
    def backend(self) -> GLBackend:
        """The current renderer as a backend for viewer.api (its colour pass kept per build)."""
        if self._backend is None or self._backend.renderer is not self.renderer:
            self._release_backend()
            self._backend = GLBackend(self.renderer)
        return self._backend

    def _release_backend(self):
        if self._backend is not None:
            self._backend.release()
            self._backend = None

    def _builtin_files(self) -> list[Path]:
        return sorted(p for folder in shaders.shader_folders() for p in Path(folder).iterdir()
                      if p.suffix in SHADER_SUFFIXES)

    def _user_files(self) -> list[Path]:
        if not self.user_path:
            return []
        return [self.user_path, *(self.user.files if self.user else [])]

    def _watched(self) -> list[Path]:
        return list(dict.fromkeys([*self._builtin_files(), *self._user_files()]))

    def poll(self) -> Reload | None:
        """Rebuild what the files changed since the last poll affect; None if nothing changed
        (or while a changed user shader is still on trial)."""
        if self.trial:
            return self._end_trial()
        changed = self.watcher.poll()
        if not changed:
            return None
        reload = Reload(changed=changed)
        if set(changed) & set(self._builtin_files()):
            self._rebuild(reload, "previewer")
        newest = max((p.stat().st_mtime for p in changed if p.exists()), default=time.time())
        if self.user_path and set(changed) & {*self._user_files(), *self._builtin_files()}:
            self.trial = (Trial(self.user_path), reload, newest)
            return self._end_trial()
        return self._finish(reload, newest)

    def _end_trial(self) -> Reload | None:
        """Once the user shader's trial is over: build it if it passed; the reload, or None."""
        trial, reload, newest = self.trial
        verdict = trial.result()
        if verdict is None:
            return None
        self.trial = None
        if self._passes(verdict):
            self._rebuild(reload, "user")
        else:
            reload.errors["user"] = verdict
        return self._finish(reload, newest)

    def _passes(self, verdict: str) -> bool:
        if verdict:
            self.errors["user"] = verdict
        return not verdict

    def _finish(self, reload: Reload, newest: float) -> Reload:
        self.watcher.watch(self._watched())  # a user shader may include other files now
        reload.seconds = max(0.0, time.time() - newest)
        return reload

    def _rebuild(self, reload: Reload, name: str):
        if self._build(name):
            reload.rebuilt.append(name)
            self.generations[name] += 1
        if name in self.errors:
            reload.errors[name] = self.errors[name]

    def _build(self, name: str) -> bool:
        """Replace program `name` by a fresh build, or keep it and record the error."""
        attribute, make = {"previewer": ("renderer", self._previewer),
                           "user": ("user", lambda: UserShader(self.ctx, self.user_path))}[name]
        try:
            program = make()
        except ShaderError as error:
            self.errors[name] = str(error)
            return False
        if getattr(self, attribute) is not None:
            getattr(self, attribute).release()
        setattr(self, attribute, program)
        self.errors.pop(name, None)
        return True

    def _previewer(self) -> GLRenderer:
        """A fresh previewer renderer, after compiling the mesh passes' shaders too (their
        passes are made when first drawn): a broken mesh shader keeps the last good build."""
        renderer = GLRenderer(ctx=self.ctx, fast_path=self.fast_path, eager=True)
        try:
            MeshPass(self.ctx).check()
        except ShaderError:
            renderer.release()
            raise
        return renderer

    def release(self):
        if self.trial:
            self.trial[0].stop()
            self.trial = None
        self._release_backend()
        self.renderer.release()
        if self.user:
            self.user.release()
