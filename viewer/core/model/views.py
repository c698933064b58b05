"""The views of docs/spec.md §4: their names and kinds, whether a view draws the complex sum
(docs/spec.md §10), and the impulses a pixel of each tests (the cost model of the renderers'
tiles and of the preview's budget). numpy-free; viewer.core.model.scene imports it and offers its
names too.
"""

from __future__ import annotations

from .settings import SURFACE_NOISES, VIEWS  # noqa: F401  (the names: the settings table's)
MESH_VIEWS = ("mesh", "mesh-uv")  # the noise on a mesh, through the orbit camera / baked into its UVs
SPECTRAL_VIEWS = ("kernel-spectrum", "noise-spectrum", "periodogram")
PANEL_LAYOUT = (("kernel", "noise"), ("kernel-spectrum", "noise-spectrum"))  # the report's figure
SIGNAL_VIEWS = ("noise", "plane")  # the views that show the signal; the others ignore it
COLOUR_VIEWS = ("noise", "plane", *MESH_VIEWS, "panels")  # a colour design's colours (§7)


def is_complex(scene) -> bool:
    """Whether the scene's view needs the complex sum: a signal other than value in a view
    that shows it (docs/spec.md §10)."""
    return scene.signal != "value" and scene.view in SIGNAL_VIEWS


def work_per_pixel(scene) -> float:
    """Impulses a pixel of the scene's view tests (1 for the closed-form views)."""
    if scene.dim == 3:  # 3×3×3 cells; the spectral sums (2M+1)² × 3 (docs/spec.md §12)
        cells = {"noise": 27 if not scene.filter else 3 * _filtered_cells(scene),
                 "noise-spectrum": 3 * (2 * scene.spectrum_window + 1) ** 2}
        return cells[scene.view] * (scene.params.impulses + 1) if scene.view in cells else 1
    cells = {"noise": 9 if not scene.filter else _filtered_cells(scene),
             "plane": 9 if not scene.filter else 25,
             **dict.fromkeys(MESH_VIEWS, 27 if not scene.filter else 125),
             "noise-spectrum": (2 * scene.spectrum_window + 1) ** 2}
    return cells[scene.view] * (scene.params.impulses + 1) if scene.view in cells else 1


def _filtered_cells(scene) -> int:
    """Cells a filtered noise pixel visits at most: (2c + 1)², c of viewer.core.l09.filtering."""
    from ..l09.filtering import Filter

    c = int(Filter.of(scene.footprint, scene.params).cells)
    return (2 * c + 1) ** 2
