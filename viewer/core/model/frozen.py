"""Frozen dataclasses that cost less to define (docs/spec.md §14).

``@frozen`` makes what ``@dataclass(frozen=True)`` makes — the same fields
(``dataclasses.fields``, ``replace``, ``asdict`` work), the same ``__init__`` (signature,
defaults, ``__post_init__``), equality and hash over the fields' tuple between objects of
the same class, the repr ``Name(field=value, …)`` and FrozenInstanceError on assignment or
deletion — but where dataclasses compiles six methods for every class at every start,
nothing is compiled here: the five are
Frozen's, shared, and ``__init__`` is one closure per class that binds the arguments by
the fields' names (its ``__signature__`` the compiled one's). Fields take plain defaults
only (no ``field()`` options), and the classes are not subclassed.
(``__dataclass_params__`` says what the dataclass decorator itself generated: fields and
``__match_args__``.)
"""

from __future__ import annotations

import dataclasses
import inspect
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
    cls.__init__ = initializer(cls, fields)
    getter = attrgetter(*names) if len(names) > 1 else lambda obj: tuple(
        getattr(obj, n) for n in names)
    cls._values = staticmethod(getter)
    return cls


def initializer(cls, fields):
    """The ``__init__`` of a @frozen class: what the dataclass decorator compiles — fields
    by position or name, their defaults, a TypeError for what it refuses, then
    ``__post_init__`` — by the fields' names, with its signature (inspect, help); the
    fields go straight into the instance's ``__dict__``, as ``object.__setattr__`` puts them."""
    names = tuple(f.name for f in fields)
    known = frozenset(names)
    defaults = {f.name: f.default for f in fields if f.default is not dataclasses.MISSING}
    post_init = getattr(cls, "__post_init__", None)
    qualname = f"{cls.__qualname__}.__init__"

    def __init__(self, *args, **kwargs):
        if args:
            kwargs = positional(args, kwargs)
        if not kwargs.keys() <= known:
            unknown = next(name for name in kwargs if name not in known)
            raise TypeError(f"{qualname}() got an unexpected keyword argument {unknown!r}")
        values = {**defaults, **kwargs}
        if len(values) < len(names):
            missing = ", ".join(repr(name) for name in names if name not in values)
            raise TypeError(f"{qualname}() missing required arguments: {missing}")
        self.__dict__.update({name: values[name] for name in names})  # in the fields' order
        if post_init is not None:
            post_init(self)

    def positional(args, kwargs) -> dict:
        """The arguments by name: `args` bound to the first fields, then `kwargs`."""
        if len(args) > len(names):
            raise TypeError(f"{qualname}() takes at most {len(names) + 1} positional arguments "
                            f"but {len(args) + 1} were given")
        named = dict(zip(names, args))
        twice = next((name for name in kwargs if name in named), None)
        if twice is not None:
            raise TypeError(f"{qualname}() got multiple values for argument {twice!r}")
        return {**named, **kwargs}

    Parameter = inspect.Parameter
    __init__.__qualname__ = qualname
    __init__.__signature__ = inspect.Signature(
        [Parameter("self", Parameter.POSITIONAL_OR_KEYWORD)]
        + [Parameter(f.name, Parameter.POSITIONAL_OR_KEYWORD, annotation=f.type,
                     default=defaults.get(f.name, Parameter.empty)) for f in fields],
        return_annotation=None)
    return __init__
