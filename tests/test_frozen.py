"""@frozen classes behave as @dataclass(frozen=True) ones (viewer.core.model.frozen, docs/spec.md §14):
each is compared with a twin that the dataclass decorator makes from the same fields."""

from __future__ import annotations

import copy
import dataclasses
import inspect
import pickle

import pytest

from viewer.core import GaborParams, Layer, Scene
from viewer.core.blender.node import BlenderParams
from viewer.core.model.checks import ParamError
from viewer.core.model.frozen import Frozen, frozen
from viewer.core.solid.params import Solid
from viewer.io.images import Output

PAIRS = [  # two different valid objects of each class
    (GaborParams(), GaborParams(K=2.0, seed=7)),
    (Layer(GaborParams()), Layer(GaborParams(), weight=0.5)),
    (BlenderParams(), BlenderParams(scale=3.0)),
    (Scene(width=8, height=8), Scene(width=8, height=8, zoom=2.0)),
    (Solid(GaborParams()), Solid(GaborParams(a=0.1))),
    (Output("a.png"), Output("a.exr", raw=True)),
]


def twin(cls):
    """The class that @dataclass(frozen=True) makes of `cls`'s fields (no methods)."""
    fields = [(f.name, f.type, dataclasses.field(default=f.default))
              for f in dataclasses.fields(cls)]
    return dataclasses.make_dataclass(cls.__name__, fields, frozen=True)


def values(obj) -> dict:
    return {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)}


@pytest.mark.parametrize("a, b", PAIRS, ids=lambda v: type(v).__name__)
def test_a_frozen_class_behaves_as_its_dataclass_twin(a, b):
    cls, other = type(a), twin(type(a))
    ta, tb = other(**values(a)), other(**values(b))
    assert inspect.signature(cls) == inspect.signature(other)
    assert cls.__init__.__qualname__ == f"{cls.__qualname__}.__init__"
    assert repr(a) == repr(ta) and repr(b) == repr(tb) and repr(a) != repr(b)
    assert hash(a) == hash(ta) and hash(b) == hash(tb)
    assert a == cls(**values(a)) and a != b and (a == b) == (ta == tb)
    assert a.__eq__(ta) is NotImplemented and a != ta  # only objects of the same class
    assert dataclasses.replace(b, **values(a)) == a and dataclasses.asdict(a) == \
        dataclasses.asdict(ta)
    assert cls.__match_args__ == other.__match_args__
    assert pickle.loads(pickle.dumps(b)) == b and copy.deepcopy(b) == b and copy.copy(b) == b
    for name in ("width", dataclasses.fields(a)[0].name):
        messages = []
        for obj in (a, ta):
            with pytest.raises(dataclasses.FrozenInstanceError) as assigned:
                setattr(obj, name, 1)
            with pytest.raises(dataclasses.FrozenInstanceError) as deleted:
                delattr(obj, name)
            messages.append((str(assigned.value), str(deleted.value)))
        assert messages[0] == messages[1]


def test_init_runs_the_checks_and_takes_positional_and_default_arguments():
    assert Layer(GaborParams(), 0.5).weight == 0.5 and Layer(GaborParams()).weight == 1.0
    with pytest.raises(ParamError):
        dataclasses.replace(GaborParams(), a=5.0)  # __post_init__ ran again
    with pytest.raises(TypeError):
        Layer()  # params has no default
    with pytest.raises(TypeError):
        Layer(GaborParams(), 1.0, 2.0)


@pytest.mark.parametrize("a, b", PAIRS, ids=lambda v: type(v).__name__)
def test_init_binds_and_refuses_arguments_as_the_compiled_one(a, b):
    """The uncompiled __init__ binds positions and names to the same fields as the twin's
    compiled one, and raises TypeError for the same calls."""
    cls, other = type(a), twin(type(a))
    given = list(values(b).values())
    for count in range(len(given) + 1):  # the first `count` fields by position, the rest by name
        names = [f.name for f in dataclasses.fields(cls)][count:]
        made, expected = cls(*given[:count], **dict(zip(names, given[count:]))), \
            other(*given[:count], **dict(zip(names, given[count:])))
        assert values(made) == values(expected) and made == b
    first = dataclasses.fields(cls)[0].name
    required = any(f.default is dataclasses.MISSING for f in dataclasses.fields(cls))
    for args, kwargs in [(given + [0], {}), (given[:1], {first: given[0]}),
                         ((), {**values(b), "no_such_field": 1}), *[((), {})] * required]:
        raised = []
        for maker in (cls, other):
            with pytest.raises(TypeError) as error:
                maker(*args, **kwargs)
            raised.append(str(error.value).split("() ", 1)[1].split(" ")[0])
        assert raised[0] == raised[1], raised  # takes, got, missing: what is wrong
    assert vars(cls(**values(b))) == values(b)  # fields stored in their order


def test_frozen_refuses_what_it_does_not_generate():
    with pytest.raises(TypeError, match="derive from Frozen"):
        @frozen
        class Plain:
            x: int = 0
    with pytest.raises(TypeError, match="field"):
        @frozen
        class Options(Frozen):
            x: list = dataclasses.field(default_factory=list)
