"""Files: atomic writes, images with their metadata (OpenImageIO), params files and the
precedence of parameter sources. Imports only viewer.core — never viewer.gl, so a numpy
render writes files on a machine without OpenGL.

Modules: ``atomic``, ``images``, ``texture`` (tiled MIP-mapped files, UDIM names),
``paramsfile``. Importing the package loads none of them.
"""
