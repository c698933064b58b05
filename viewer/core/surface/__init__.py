"""Noise on surfaces (docs/spec.md §4, §13): surface noise, meshes, the orbit and plane
cameras, the UV bake's host side. numpy only.

Modules: ``noise``, ``params``, ``mesh``, ``orbit``, ``plane``, ``bake``.
"""
