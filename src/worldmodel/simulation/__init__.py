"""The simulated robot of chapter 4.3: its world and percepts, its logs, and the harness that
replays a log into locators and compares them.

* :mod:`~worldmodel.simulation.simulator` -- §4.3.1: a world, a path, a limited view, noisy
  percepts and odometry;
* :mod:`~worldmodel.simulation.logs` -- §4.3.1: the log format and the log player;
* :mod:`~worldmodel.simulation.harness` -- §4.3.2: replay a log into locators, their errors,
  truth coverage and step times, and the recovery after a kidnapping.
"""

from worldmodel.core.lazy import lazy_modules

__all__ = ["harness", "logs", "simulator"]

__getattr__, __dir__ = lazy_modules(__name__, __all__)
