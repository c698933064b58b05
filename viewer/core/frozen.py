"""Frozen dataclasses that cost less to define (docs/spec.md §14).

``@frozen`` makes what ``@dataclass(frozen=True)`` makes — the same fields
(``dataclasses.fields``, ``replace``, ``asdict`` work), the same ``__init__`` (signature,
defaults, ``__post_init__``), equality and hash over the fields' tuple between objects of
the same class, the repr ``Name(field=value, …)`` and FrozenInstanceError on assignment or
deletion — but where dataclasses compiles six methods for every class at every start
(0.1–0.7 ms each, ~2.9 ms for a render's classes), only ``__init__`` is compiled here; the
other five are Frozen's, shared. Fields take plain defaults only (no ``field()`` options),
and the classes are not subclassed. (``__dataclass_params__`` says what the dataclass
decorator itself generated: fields and ``__match_args__``.)
"""

from __future__ import annotations

import dataclasses
from operator import attrgetter
from reprlib import recursive_repr


class Frozen:
    """The methods ``@dataclass(frozen=True)`` generates per class, once for all of them."""

    __slots__ = ()
    _values = staticmethod(lambda obj: ())  # @frozen: the class's fields as a tuple

    def __eq__(self, other):
        if other.__class__ is self.__class__:
            return self._values(self) == self._values(other)
        return NotImplemented

    def __hash__(self):
        return hash(self._values(self))

    @recursive_repr()
    def __repr__(self):
        pairs = zip(self.__match_args__, self._values(self))
        return f"{self.__class__.__qualname__}({', '.join(f'{n}={v!r}' for n, v in pairs)})"

    def __setattr__(self, name, value):
        raise dataclasses.FrozenInstanceError(f"cannot assign to field {name!r}")

    def __delattr__(self, name):
        raise dataclasses.FrozenInstanceError(f"cannot delete field {name!r}")


def frozen(cls):
    """``@dataclass(frozen=True)`` for a subclass of Frozen (see the module's docstring)."""
    if not issubclass(cls, Frozen):
        raise TypeError(f"@frozen: {cls.__name__} must derive from Frozen")
    cls = dataclasses.dataclass(init=False, repr=False, eq=False)(cls)
    fields = dataclasses.fields(cls)
    plain = dataclasses.field()
    for f in fields:
        if (f.default_factory, f.init, f.repr, f.hash, f.compare, f.kw_only) != (
                plain.default_factory, True, True, None, True, False):
            raise TypeError(f"@frozen: {cls.__name__}.{f.name} has field() options")
    names = [f.name for f in fields]
    defaults = {f"__default_{f.name}": f.default for f in fields
                if f.default is not dataclasses.MISSING}
    args = "".join(f", {n}=__default_{n}" if f"__default_{n}" in defaults else f", {n}"
                   for n in names)
    body = "".join(f"\n    __set(self, {n!r}, {n})" for n in names)
    if hasattr(cls, "__post_init__"):
        body += "\n    self.__post_init__()"
    scope = {"__set": object.__setattr__, **defaults}
    exec(f"def __init__(self{args}):{body}\n    pass", scope)
    init = scope["__init__"]
    init.__qualname__ = f"{cls.__qualname__}.__init__"
    init.__annotations__ = {**{f.name: f.type for f in fields}, "return": None}
    cls.__init__ = init
    getter = attrgetter(*names) if len(names) > 1 else lambda obj: tuple(
        getattr(obj, n) for n in names)
    cls._values = staticmethod(getter)
    return cls
