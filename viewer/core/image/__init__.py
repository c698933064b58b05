"""From values to pictures (docs/spec.md §2, §4, §10): signals of the complex sum, display
mapping, colour maps, layered sums and the window's readouts. numpy only.

Modules: ``signals``, ``display``, ``colormap``, ``layers``, ``readouts``.
"""
