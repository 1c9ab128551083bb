"""The floor below ``humanobs``, ``transfer`` and ``robot``: pieces all of them share.

Nothing here knows about grasps. It holds what every package needs in the same form, so that no
package has to import a peer (``humanobs`` and ``transfer`` never import each other) or the wiring
layer above them (``scalegrasp``):

* :mod:`scalegrasp_common.figstyle` -- one figure style for every plot the project writes (size,
  fonts, dpi, PNG plus a vector copy for papers);
* :mod:`scalegrasp_common.provenance` -- the versions of scalegrasp and of the libraries that
  change results (MuJoCo, numpy, OpenCV, ...), recorded in every result file.

It imports only the standard library at import time; each module imports what it needs.
"""
