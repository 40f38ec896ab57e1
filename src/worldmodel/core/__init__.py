"""The shared core of the package: what every part of the thesis builds on.

* :mod:`~worldmodel.core.geometry` -- rotations (2.3)-(2.6), homogeneous transforms
  (2.7)/(2.8), planar poses and odometry (A.2)-(A.5), angles and atan2 (A.6)-(A.8);
* :mod:`~worldmodel.core.roots` -- solving ``f(x) = 0`` (appendix A.1: Newton and a bracketing
  solver);
* :mod:`~worldmodel.core.field` -- the soccer fields of chapter 4 as data, and the geometry of
  line landmarks (4.14)-(4.27);
* :mod:`~worldmodel.core.exceptions` -- the package's errors: a geometric impossibility (a pixel
  on or above the horizon, a point behind the camera), no root, nothing detected;
* :mod:`~worldmodel.core.validation` -- the argument checks of the public API (a
  ``ValueError`` that names the argument, its value and the allowed range);
* :mod:`~worldmodel.core.jit` -- the numba options of the compiled kernels;
* :mod:`~worldmodel.core.parallel` -- the studies' tasks in order on any executor (a process
  pool, a dask cluster), the results independent of the worker.

Nothing in the core imports another part of the package.
"""

from worldmodel.core.lazy import lazy_modules

__all__ = ["exceptions", "field", "geometry", "jit", "roots", "sequences", "validation", "lazy",
           "parallel"]

__getattr__, __dir__ = lazy_modules(__name__, __all__)
