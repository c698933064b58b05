"""The core: Gabor noise as numbers, numpy only (never moderngl, OpenImageIO or imgui).

Public names
------------
ParamError
    A value outside its valid range; ``flag`` names the command-line flag.
GaborParams, Layer
    The parameters of one noise (docs/spec.md §2) and one weighted noise of a layered design.
Scene
    What to render: noises, frame (docs/spec.md §1), view (docs/spec.md §4), colour map, tileable grid.
CellGrid, CellAnchor
    The impulses' grid, and where a view sits on it.
PRESETS, preset
    The named parameter sets of docs/spec.md §5.

Modules: ``checks``, ``params``, ``grid``, ``scene``, ``presets``, ``colormap``, ``reference``
(the numpy twin), ``spectrum``, ``layers``, ``display``, ``readouts``.
"""

from .model.checks import ParamError
from .model.grid import CellAnchor, CellGrid
from .model.params import GaborParams, Layer
from .model.presets import PRESETS, preset
from .model.scene import Scene

__all__ = ["ParamError", "GaborParams", "Layer", "Scene", "CellGrid", "CellAnchor", "PRESETS",
           "preset"]
