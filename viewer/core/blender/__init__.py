"""Blender's Gabor Texture node reimplemented (docs/spec.md §11). numpy only.

Modules: ``node`` (its inputs and the numpy twin of shaders/lib/blender_gabor.glsl).
"""
