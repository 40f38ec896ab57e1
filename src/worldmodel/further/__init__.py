"""Chapter 5: the thesis' further work, done (beyond the thesis).

* :mod:`~worldmodel.further.joint_models` -- §5.1: the ball with the pose in one constraint
  net, the camera tilt as an interval variable;
* :mod:`~worldmodel.further.tuning` -- §5.2: parameters found by differential evolution in
  simulation;
* :mod:`~worldmodel.further.inconsistency` -- §5.3: the ways to handle inconsistent data
  compared;
* :mod:`~worldmodel.further.refinement` -- §5.4: boundary-refining covers, the package
  learning from a paving;
* :mod:`~worldmodel.further.solver_comparison` -- §5.4: the constraint method against the
  interval solver Codac.
"""

from worldmodel.core.lazy import lazy_modules

__all__ = ["inconsistency", "joint_models", "refinement", "solver_comparison", "tuning"]

__getattr__, __dir__ = lazy_modules(__name__, __all__)
