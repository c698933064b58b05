"""Shaders for other engines (``gabor snippet``, docs/spec.md §5): the portable library
packaged per target. Imports viewer.core and viewer.gl's shader sources.

Modules: ``targets`` (their names; imports nothing), ``glsl`` (the 2-D noise), ``solid``
(solid noise), ``blender`` (Blender's node).

``registry``: ``generate(target, scene)``, the program of `target` for the scene's noise
model (SNIPPETS: model name → generator).
"""

