"""The OpenGL layer: contexts, shader sources, the renderer and its passes, user shaders, the
snippet for other engines, and the backend interface (numpy or GL) the API chooses once.

Imports only viewer.core. Modules: ``context`` (EGL, OSMesa, availability), ``shaders``
(sources, ``#include``, file:line errors), ``shaderdir`` (where they live: shaders/lib and
shaders/app), ``codes`` (the enum codes, read from the GLSL's #defines), ``uniforms`` (the one table of the previewer's
uniforms), ``quad`` (the fullscreen pass), ``renderer``, ``colorpass``, ``usershader``,
``snippet`` (``targets``: the engines it writes for), ``backend``. Importing the package loads none of them (nor moderngl).
"""
