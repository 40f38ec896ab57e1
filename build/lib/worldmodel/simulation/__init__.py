"""The simulated robot of chapter 4.3: its world and percepts, its logs, and the harness that
replays a log into locators and compares them.

* :mod:`~worldmodel.simulation.simulator` -- §4.3.1: a world, a path, a limited view, noisy
  percepts and odometry;
* :mod:`~worldmodel.simulation.logs` -- §4.3.1: the log format and the log player;
* :mod:`~worldmodel.simulation.harness` -- §4.3.2: replay a log into locators, their errors,
  truth coverage and step times, and the recovery after a kidnapping.
"""

import importlib

__all__ = ["harness", "logs", "simulator"]


def __getattr__(name: str):
    """The modules, imported when first used (PEP 562)."""
    if name in __all__:
        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)
