"""The render pipeline: from a scene to the raw values, bands and pictures that files and the
window show, the same on either backend (docs/spec.md §5, §6).

Modules: ``backend`` (the Backend interface), ``composite`` (the views built from others:
periodogram, panels, layered sums, the complex sum's signals, the blender generator's
bands), ``twin`` (the numpy backend: the float64 twins, no OpenGL), ``glbackend`` (the GL
backend: viewer.gl's drawing behind the interface), ``choose`` (a backend from its name, the
process's headless context, the refusal of the views that draw with OpenGL), ``picture``
(display mapping, colour maps and their blur, the mesh view's Lambert shade, the streamed
bands of a picture), ``bigtex`` (the scenes of MIP levels and UDIM tiles, the square tiles
of a distributed render), ``cluster`` (rendering on a Dask cluster).

Imports viewer.core, viewer.gl and viewer.io; the faces above it (api, preview, cli, bench)
import it. Importing the package loads none of its modules (nor numpy). (Not viewer.render:
a subpackage of that name would shadow the face's ``viewer.render`` function.)
"""
