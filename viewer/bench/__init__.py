"""``gabor bench``: the project's benchmark (docs/spec.md §14, figures in bench/README.md).

Modules: ``main`` (the cases, the tables and the window, fit and mesh benches), ``paths``
(the noise view's two GL paths, Mesa's shader cache, whole processes against Blender's node),
``startup`` (start-up costs measured in fresh processes), ``scale`` (big exports in process
and on Dask workers, the tiled writer's rate).
"""
