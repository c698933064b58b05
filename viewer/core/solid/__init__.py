"""Solid (3-D) noise (docs/spec.md §12): its stream and noise, parameters, scene settings,
slice spectra and views. numpy only.

Modules: ``noise``, ``params``, ``settings``, ``spectrum``, ``views``.
"""
