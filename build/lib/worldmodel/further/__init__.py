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

import importlib

__all__ = ["inconsistency", "joint_models", "refinement", "solver_comparison", "tuning"]


def __getattr__(name: str):
    """The modules, imported when first used (PEP 562)."""
    if name in __all__:
        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)
