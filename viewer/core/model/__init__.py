"""The scene model: values and their checks, the noise parameters, the cell grid, the scene,
presets, the views' names and costs, and which flags a scene uses. numpy only.

Modules: ``checks``, ``params``, ``grid``, ``scene``, ``presets``, ``views``, ``applicable``,
``frozen``.
"""
