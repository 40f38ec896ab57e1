"""Chapter 4 of the thesis: self-localization on a soccer field with constraints, and the
particle filter it is compared with (*Lokalisierung mit Constraints*).

* :mod:`~worldmodel.localization.percepts` -- §4.1: what a robot perceives (line and landmark
  percepts) and the tolerances ε;
* :mod:`~worldmodel.localization.percept_constraints` -- §4.1: percept constraints (4.1)-(4.30)
  as unions of boxes;
* :mod:`~worldmodel.localization.constraint_locator` -- §4.2: the prediction with odometry,
  the integration of percepts (algorithms 4 and 5), IDR (4.35), the estimate, and the
  :class:`~worldmodel.localization.constraint_locator.ConstraintLocator`;
* :mod:`~worldmodel.localization.constraint_kernels` -- §4.1-§4.2 compiled: one locator step
  on plain box arrays (numba);
* :mod:`~worldmodel.localization.particle_filter` -- §4.3.2: the Monte Carlo particle filter
  (MCPF), with :mod:`~worldmodel.localization.particle_kernels` its compiled kernels.

The compiled kernels are numba functions; they are compiled on first use (and cached).
"""

from worldmodel.core.lazy import lazy_modules

__all__ = ["constraint_kernels", "constraint_locator", "particle_filter", "particle_kernels", "percept_constraints", "percepts"]

__getattr__, __dir__ = lazy_modules(__name__, __all__)
