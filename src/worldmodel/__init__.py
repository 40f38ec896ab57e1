"""worldmodel -- the tested library under the companion book to H. Mellmann's thesis
*Ein anderes Modell der Welt* (HU Berlin, 2011).

The package is laid out as the thesis is; each part is a subpackage, imported when first used
(``import worldmodel`` loads none of its modules, nor numba or OpenCV):

* ``core`` -- what every part builds on: geometry and angles, roots, the field, the package's
  exceptions, argument checks;
* ``vision`` -- chapter 2: the camera, tilt and roll from reference objects, their error
  analysis, and the experiments of §2.4 on synthetic images;
* ``constraints`` -- chapter 3: constraints as sets, IK and Amb, propagation (BSCP, MCI),
  boxes and unions of boxes;
* ``localization`` -- chapter 4: percepts and percept constraints, the constraint locator and
  its compiled kernels, the particle filter it is compared with;
* ``simulation`` -- §4.3: the simulator, its logs, the harness that replays and compares;
* ``further`` -- chapter 5, beyond the thesis: joint models, tuning, inconsistency handling,
  refinement, the comparison with Codac;
* ``plotting`` -- drawing the book's figures (nothing computational imports it);
* ``book`` -- the chapters' own tooling: glue for the site and JupyterLab, interactive
  figures, the readability check, progress bars.

Layers point down only: ``vision`` and ``constraints`` on ``core``, ``localization`` on
``constraints``, ``simulation`` on both, ``further`` on ``simulation``; ``plotting`` and
``book`` on top (tests/unit/test_layers.py fails on an import that points up or closes a
cycle). The book's page *The package* maps every module to the thesis sections it
implements and draws the layers from the imports.
"""

from worldmodel.core.lazy import lazy_modules

__version__ = "0.1.0"

__all__ = ["core", "vision", "constraints", "localization", "simulation", "further",
           "plotting", "book"]


__getattr__, _dir = lazy_modules(__name__, __all__)


def __dir__() -> list[str]:
    return sorted([*_dir(), "__version__"])
