"""Gabor noise by example (docs/spec.md §7). numpy only.

Modules: ``exemplar`` (checks, the spectrum estimate, the random-phase baseline),
``decompose`` (the spectrum as a sparse sum of Gabor atoms, the design).
"""
