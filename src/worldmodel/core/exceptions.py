"""The package's exceptions: where a computation is geometrically impossible or has no answer.

Bad *input* (a wrong type, a value out of range, NaN) raises a plain :class:`ValueError` that
names the argument. The classes here are the documented *domain* errors: the input is valid,
but the thesis' formula has no result for it. Every one subclasses :class:`ValueError`, so code
that treats all refusals alike can catch that. This module is their one import path:
``from worldmodel.core.exceptions import HorizonError`` (the modules that raise them do not
re-export them).

The exceptions, when they are raised and by which module:

* ``HorizonError`` -- a pixel on or above the horizon: its ray never meets the ground (2.14);
  :mod:`~worldmodel.vision.camera`.
* ``BehindCameraError`` -- a point on or behind the image plane has no image (2.1);
  :mod:`~worldmodel.vision.camera`.
* ``NoRootError`` -- no root in the admissible range, or no convergence (A.1);
  :mod:`~worldmodel.core.roots`.
* ``AmbiguousRootError`` -- several roots: the data do not decide;
  :mod:`~worldmodel.vision.reference`.
* ``DegenerateCornerError`` -- the projected corner angle does not depend on the tilt;
  :mod:`~worldmodel.vision.reference`.
* ``NotInViewError`` -- the reference object is not completely inside the image;
  :mod:`~worldmodel.vision.error_analysis`.
* ``NotDetectedError`` -- a detector finds no such object in the image;
  :mod:`~worldmodel.vision.detection`.
"""

from __future__ import annotations

__all__ = [
    "HorizonError", "BehindCameraError", "NoRootError", "AmbiguousRootError",
    "DegenerateCornerError", "NotInViewError", "NotDetectedError",
]


class HorizonError(ValueError):
    """A pixel on or above the horizon line: its viewing ray never meets the ground (2.14).

    Raised by :meth:`worldmodel.vision.camera.Camera.ground_point` and
    :func:`worldmodel.vision.camera.ground_intersection`.
    """


class BehindCameraError(ValueError):
    """A point on or behind the camera's image plane has no image (2.1).

    That is a point with x <= 0 in camera coordinates.
    """


class NoRootError(ValueError):
    """No root in the admissible range, or the iteration did not converge."""


class AmbiguousRootError(NoRootError):
    """Several roots in the admissible range: the data do not decide which is the true value.

    ``roots`` holds them (ascending). Narrow the bracket, e.g. to the joint-based estimate plus
    or minus its error, to select one.

    Parameters
    ----------
    message : str
        The error message.
    roots : list of float
        The roots found in the admissible range; stored sorted ascending as ``roots``.
    """

    def __init__(self, message: str, roots: list[float]) -> None:
        super().__init__(message)
        self.roots = sorted(roots)


class DegenerateCornerError(ValueError):
    """The projected corner angle does not depend on the tilt: the corner carries no information.

    Raised by :func:`worldmodel.vision.reference.tilt_from_corner` when the oriented residual (2.27)
    varies by less than a tolerance over the whole admissible tilt range. This happens when the
    robot stands on one of the corner's lines and looks along it (the line passes through the
    point below the camera, straight ahead) while the other line runs sideways.
    """


class NotInViewError(ValueError):
    """The reference object is not completely inside the image: the method cannot be applied."""


class NotDetectedError(ValueError):
    """A detector of :mod:`worldmodel.vision.detection` finds no such object in the image.

    The one "not seen" outcome of every detector (ball, lines, corners, grid, goal posts,
    robots): it never returns None or an empty result for an object it does not see. The
    message says what was looked for and why it was not accepted (no pixels of the colour, too
    small, no line segments, ...).
    """
