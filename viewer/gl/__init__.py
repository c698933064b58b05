"""The OpenGL layer: contexts, shader sources, the renderer and its passes, user shaders, and
what the GL backend draws (the backend interface and the composite views are viewer.pipeline's).

Imports only viewer.core. Modules: ``context`` (EGL, OSMesa, availability), ``shaders``
(sources, ``#include``, file:line errors), ``shaderdir`` (where they live: shaders/lib and
shaders/app), ``codes`` (the enum codes, read from the GLSL's #defines), ``uniforms`` (the one table of the previewer's
uniforms), ``quad`` (the fullscreen pass), ``renderer``, ``fastpath``, ``colorpass``,
``meshpass``, ``blendergl``, ``usershader``, ``trial``, ``drawing`` (the GL backend's draws).
Importing the package loads none of them (nor moderngl).
"""
