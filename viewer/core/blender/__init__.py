"""Blender's Gabor Texture node reimplemented (docs/spec.md §11). numpy only.

Modules: ``node`` (its inputs and the numpy twin of shaders/blender_gabor.glsl).
"""
