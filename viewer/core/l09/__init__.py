"""The 2009 paper's 2-D noise (docs/spec.md §2, §3): the numpy twin of the impulse stream,
its analytic filter, its spectra and the spectrum table. numpy only.

Modules: ``reference`` (the numpy twin of every view), ``filtering``, ``spectrum``, ``table``,
``window`` (the smooth kernel window's spectrum table).
"""
