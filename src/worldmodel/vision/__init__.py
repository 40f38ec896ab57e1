"""Chapter 2 of the thesis: the distances to objects from one camera, corrected by reference
objects (*Visuelle Distanzbestimmung anhand von Referenzobjekten*).

* :mod:`~worldmodel.vision.camera` -- the pinhole camera of §2.1: projection (2.1), pixels to
  rays (2.10)/(2.11), ground points (2.12)-(2.14), the horizon (2.2);
* :mod:`~worldmodel.vision.robots` -- the robots of appendix B and their cameras;
* :mod:`~worldmodel.vision.reference` -- §2.2: tilt and roll from reference objects (a ball
  of known size, field-line corners, goal posts by the intercept theorem, the neck);
* :mod:`~worldmodel.vision.error_analysis` -- §2.3: the error analyses of those methods;
* :mod:`~worldmodel.vision.walk` -- §2.4: a walking robot whose joints lie (true and
  joint-based camera poses);
* :mod:`~worldmodel.vision.render` -- §2.4: synthetic camera images with their ground truth;
* :mod:`~worldmodel.vision.detection` -- §2.4: OpenCV detectors of the reference objects in an
  image (ball, lines, corners, grid, goal posts, another robot);
* :mod:`~worldmodel.vision.measurements` -- §2.4: from detections to the angles and distances
  the methods of §2.2 take;
* :mod:`~worldmodel.vision.experiments` -- the experiments of §2.4, as chapter 2.4 runs them;
* :mod:`~worldmodel.vision.opencv` -- OpenCV, imported on first use.

The renderer and the detectors need OpenCV; they are imported only when used.
"""

from worldmodel.core.lazy import lazy_modules

__all__ = ["camera", "robots", "reference", "error_analysis", "walk", "render", "detection",
           "measurements", "experiments", "opencv"]

__getattr__, __dir__ = lazy_modules(__name__, __all__)
