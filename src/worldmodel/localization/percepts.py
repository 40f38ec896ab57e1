r"""What a robot perceives, in its own coordinates (thesis §4.1): the percept data types.

All percepts are given in the *robot frame on the ground*: origin below the robot, x
forward, y to the left, angles counter-clockwise from x. They are the "abstract sensors" of
§4.1 -- the output of image processing plus the camera geometry of chapter 2.

* :class:`LinePercept` -- a seen line segment ``(d, beta, t_min, t_max)`` (4.17): ``d >= 0`` is
  the distance from the robot to the (infinite) line, ``beta`` the direction, in robot
  coordinates, from the robot to the foot of its perpendicular on the line, and
  ``t_min <= t_max`` the ends along the local line direction ``beta - pi/2``
  (the convention of :meth:`worldmodel.core.field.LineLandmark.local`).
* :class:`LandmarkPercept` -- a pylon or goal post of a colour seen at ``distance`` (4.10)
  and ``bearing`` (the corrected (4.11): the direction from the robot to the landmark, in
  robot coordinates).

The constraints built from them are in :mod:`worldmodel.localization.percept_constraints`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from collections.abc import Mapping, Sequence
from typing import Literal, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from worldmodel.core import validation as v
from worldmodel.core.field import landmark_colour, local_line_points
from worldmodel.core.geometry import normalize_angle

__all__ = ["LinePercept", "LandmarkPercept", "Percept", "Tolerances", "pack_percepts",
           "LINE", "LANDMARK", "DEFAULT_K_SIGMA", "MAX_PERCEPT_DISTANCE"]

Array = NDArray[np.float64]

#: The largest length, in mm, in a percept: a line's distance ``d`` and ends ``t_min``,
#: ``t_max``, a landmark's ``distance`` -- 100 km. A robot's camera sees a few metres; the
#: bound only refuses garbage (``1e155``, whose square overflows in every sensor model) and
#: keeps the locators' arithmetic far from floating-point overflow.
MAX_PERCEPT_DISTANCE = 1e8


def _length(name: str, value: object, *, lo: float) -> float:
    """A percept length in ``[lo, MAX_PERCEPT_DISTANCE]`` (``lo`` = -MAX for the ends)."""
    x = v.finite_scalar(name, value)
    if not lo <= x <= MAX_PERCEPT_DISTANCE:
        raise ValueError(f"{name} must lie in [{lo:g}, {MAX_PERCEPT_DISTANCE:g}] mm "
                         f"(MAX_PERCEPT_DISTANCE), got {x!r}")
    return x


@dataclass(frozen=True)
class LinePercept:
    r"""A seen line segment in robot coordinates, ``(d, beta, t_min, t_max)`` (4.17).

    ``false_positive`` is ground-truth metadata set by the simulator for spurious lines; the
    locators never read it.

    Parameters
    ----------
    d : float
        Distance from the robot to the (infinite) line, mm, in ``[0, MAX_PERCEPT_DISTANCE]``.
    beta : float
        Direction from the robot to the foot of its perpendicular on the line, rad, robot
        coordinates; any finite value, stored normalized to (-pi, pi].
    t_min, t_max : float
        The segment's ends along the local line direction ``beta - pi/2``, mm,
        ``t_min <= t_max``, each in ``[-MAX_PERCEPT_DISTANCE, MAX_PERCEPT_DISTANCE]``.
    false_positive : bool, optional
        True for a spurious line of the simulator (default False).

    Raises
    ------
    ValueError
        If an argument is not finite, out of its range, ``t_min > t_max``, or
        ``false_positive`` is not a bool.
    """

    d: float
    beta: float
    t_min: float
    t_max: float
    false_positive: bool = False

    def __post_init__(self) -> None:
        d = v.finite_scalar("d", self.d)
        if d < 0:
            raise ValueError(f"d must be >= 0 (a distance), got {d!r}")
        object.__setattr__(self, "d", _length("d", d, lo=0.0))
        object.__setattr__(self, "beta",
                           float(normalize_angle(v.finite_scalar("beta", self.beta))))
        t0, t1 = v.ordered_pair("t_min", self.t_min, "t_max", self.t_max)
        object.__setattr__(self, "t_min", _length("t_min", t0, lo=-MAX_PERCEPT_DISTANCE))
        object.__setattr__(self, "t_max", _length("t_max", t1, lo=-MAX_PERCEPT_DISTANCE))
        object.__setattr__(self, "false_positive", v.flag("false_positive", self.false_positive))

    @classmethod
    def from_points(cls, q1: ArrayLike, q2: ArrayLike, false_positive: bool = False
                    ) -> "LinePercept":
        """The percept of the segment ``q1``-``q2`` given in robot coordinates.

        Parameters
        ----------
        q1, q2 : array_like, shape (2,)
            The segment's end points in robot coordinates, mm; they must differ and lie
            within ``MAX_PERCEPT_DISTANCE`` of the robot on each axis.
        false_positive : bool, optional
            True for a spurious line of the simulator (default False).

        Returns
        -------
        LinePercept
            The percept ``(d, beta, t_min, t_max)`` of the segment, ``d >= 0``.

        Raises
        ------
        ValueError
            If a point is not a finite 2-vector, the points coincide, or lie too far away.
        """
        a = v.finite_array("q1", q1, ndim=(1,), last=2)
        b = v.finite_array("q2", q2, ndim=(1,), last=2)
        if np.allclose(a, b):
            raise ValueError(f"q1 and q2 must differ, got {v.show(a)} twice")
        if max(np.max(np.abs(a)), np.max(np.abs(b))) > MAX_PERCEPT_DISTANCE:
            raise ValueError(f"q1 and q2 must lie within MAX_PERCEPT_DISTANCE = "
                             f"{MAX_PERCEPT_DISTANCE:g} mm of the robot, got q1 = {v.show(a)}, "
                             f"q2 = {v.show(b)}")
        direction = math.atan2(b[1] - a[1], b[0] - a[0])
        n_dir = np.array([math.cos(direction), math.sin(direction)])
        normal = np.array([-n_dir[1], n_dir[0]])
        signed = float(normal @ a)
        if signed < 0:                       # make d >= 0: flip the direction
            direction += math.pi
            n_dir, normal, signed = -n_dir, -normal, -signed
        beta = direction + math.pi / 2      # direction of the foot point
        # local direction is beta - pi/2 = direction; t along it
        t = sorted((float(n_dir @ a), float(n_dir @ b)))
        return cls(signed, beta, t[0], t[1], false_positive=false_positive)

    @property
    def points(self) -> Array:
        """The two end points in robot coordinates, shape ``(2, 2)``."""
        return local_line_points(self.d, self.beta, np.array([self.t_min, self.t_max]))

    @property
    def length(self) -> float:
        """The seen segment's length ``t_max - t_min``, mm."""
        return self.t_max - self.t_min

    def as_tuple(self) -> tuple[float, float, float, float]:
        """The percept as the tuple ``(d, beta, t_min, t_max)`` (4.17).

        Returns
        -------
        d, beta, t_min, t_max : float
            The distance (mm), the direction (rad) and the two ends (mm).
        """
        return (self.d, self.beta, self.t_min, self.t_max)


@dataclass(frozen=True)
class LandmarkPercept:
    """A pylon or goal post seen at ``distance`` (mm, > 0) and ``bearing`` (rad).

    ``colour`` is what tells landmarks apart (see :class:`worldmodel.core.field.PointLandmark`);
    ``kind`` is ``"pylon"`` or ``"post"``. ``false_positive`` as for :class:`LinePercept`.

    Parameters
    ----------
    colour : str
        The landmark's colour: one of :data:`~worldmodel.core.field.COLOUR_NAMES` or several
        joined by ``"-"`` (``"pink-blue"``); whether the field has such a landmark is checked
        where the percept is used.
    distance : float
        Distance from the robot to the landmark (4.10), mm, in
        ``(0, MAX_PERCEPT_DISTANCE]``.
    bearing : float
        Direction from the robot to the landmark (the corrected (4.11)), rad, robot
        coordinates; any finite value, stored normalized to (-pi, pi].
    kind : {"post", "pylon"}, optional
        The landmark's kind (default ``"post"``).
    false_positive : bool, optional
        True for a spurious landmark of the simulator (default False).

    Raises
    ------
    ValueError
        If ``colour`` is not a string of colour names (``"bogus"``), ``kind`` is not one of
        the two, or a number is not finite or out of its range.
    """

    colour: str
    distance: float
    bearing: float
    kind: Literal["pylon", "post"] = "post"
    false_positive: bool = False

    def __post_init__(self) -> None:
        landmark_colour("colour", self.colour)
        v.choice("kind", self.kind, ("pylon", "post"))
        object.__setattr__(self, "distance", _length(
            "distance", v.positive_scalar("distance", self.distance), lo=0.0))
        object.__setattr__(self, "bearing",
                           float(normalize_angle(v.finite_scalar("bearing", self.bearing))))
        object.__setattr__(self, "false_positive", v.flag("false_positive", self.false_positive))

    @property
    def point(self) -> Array:
        """The landmark's position in robot coordinates."""
        return self.distance * np.array([math.cos(self.bearing), math.sin(self.bearing)])


Percept = Union[LinePercept, LandmarkPercept]


#: the tolerance factor of the default :class:`Tolerances`: every epsilon spans this many
#: standard deviations of the noise it is meant for (chosen in chapter 4.3 so that the true
#: pose stays inside the constraint in at least 99 % of the frames of the default scenario)
DEFAULT_K_SIGMA = 3.5


@dataclass(frozen=True)
class Tolerances:
    r"""The tolerances ``epsilon`` of the percept constraints (4.3), (4.12), (4.13), (4.28)-(4.30).

    Distances are measured less exactly the farther away they are, so the two distance
    tolerances grow with the measured distance ``d``: ``eps = a + b d``. The defaults are
    :data:`DEFAULT_K_SIGMA` = 3.5 times the standard deviations of the simulator's default
    :class:`~worldmodel.simulation.simulator.SensorNoise` (line distance 30 mm + 2 %,
    direction 0.05 rad, ends 50 mm; landmark distance 50 mm + 5 %, bearing 0.03 rad) -- see
    :meth:`for_noise`.

    Parameters
    ----------
    line_d, line_d_relative : float, optional
        ``eps_d = line_d + line_d_relative * d`` of (4.28), mm and a fraction of ``d``
        (``line_d > 0``, ``line_d_relative >= 0``; defaults 105 mm and 0.07).
    line_beta : float, optional
        ``eps_beta`` of (4.29), rad, > 0 (default 0.175).
    line_t : float, optional
        ``eps_t`` of (4.30), mm, > 0 (default 175).
    landmark_d, landmark_d_relative : float, optional
        ``eps_d = landmark_d + landmark_d_relative * d`` of (4.12), mm and a fraction of ``d``
        (``landmark_d > 0``, ``landmark_d_relative >= 0``; defaults 175 mm and 0.175).
    landmark_beta : float, optional
        ``eps_beta`` of (4.13), rad, > 0 (default 0.105).
    k_sigma : float, optional
        How many standard deviations of the noise the tolerances span (> 0; default
        :data:`DEFAULT_K_SIGMA`). Only the point filter of the constraint locator reads it,
        to turn each ``eps`` into a standard deviation ``eps / k_sigma``; the constraints
        themselves use the ``eps``.

    Raises
    ------
    ValueError
        If a tolerance is not a finite number > 0 (a relative one >= 0).
    """

    line_d: float = 105.0
    line_d_relative: float = 0.07
    line_beta: float = 0.175
    line_t: float = 175.0
    landmark_d: float = 175.0
    landmark_d_relative: float = 0.175
    landmark_beta: float = 0.105
    k_sigma: float = DEFAULT_K_SIGMA

    def __post_init__(self) -> None:
        for name in ("line_d", "line_beta", "line_t", "landmark_d", "landmark_beta",
                     "k_sigma"):
            object.__setattr__(self, name, v.positive_scalar(name, getattr(self, name)))
        for name in ("line_d_relative", "landmark_d_relative"):
            object.__setattr__(self, name, v.positive_scalar(name, getattr(self, name),
                                                             allow_zero=True))

    @classmethod
    def for_noise(cls, noise: object, k_sigma: float = DEFAULT_K_SIGMA) -> "Tolerances":
        """``k_sigma`` times the standard deviations of a noise model.

        ``noise`` is anything with the attributes of
        :class:`~worldmodel.simulation.simulator.SensorNoise` (``line_d``, ``line_d_relative``,
        ``line_beta``, ``line_t``, ``landmark_d``, ``landmark_d_relative``, ``landmark_beta``
        -- the names of this class's fields).
        Zero sigmas give the smallest tolerance ``1e-9`` (a constraint needs ``eps > 0``).

        Parameters
        ----------
        noise : object
            The noise model: its attributes are the standard deviations (mm, a fraction of
            the distance, rad).
        k_sigma : float, optional
            The factor, > 0 (default :data:`DEFAULT_K_SIGMA`).

        Returns
        -------
        Tolerances
            The tolerances ``k_sigma`` times the sigmas, with this ``k_sigma``.

        Raises
        ------
        ValueError
            If ``k_sigma`` is not > 0, ``noise`` lacks an attribute, or the products are not
            finite.
        """
        k = v.positive_scalar("k_sigma", k_sigma)
        try:
            vals = [float(getattr(noise, a)) for a in (
                "line_d", "line_d_relative", "line_beta", "line_t", "landmark_d",
                "landmark_d_relative", "landmark_beta")]
        except (AttributeError, TypeError, ValueError):
            raise ValueError("noise must have the attributes of simulator.SensorNoise, got "
                             f"{type(noise).__name__}") from None
        ld, ldr, lb, lt, md, mdr, mb = scaled = [k * x for x in vals]
        if not all(math.isfinite(x) for x in scaled):
            raise ValueError(f"k_sigma = {k!r} is too large (or noise's sigmas are not finite): "
                             f"k_sigma times the sigmas {vals!r} overflows")
        tiny = 1e-9
        return cls(max(ld, tiny), ldr, max(lb, tiny), max(lt, tiny), max(md, tiny), mdr,
                   max(mb, tiny), k)

    def line_distance(self, d: float) -> float:
        """The distance tolerance ``eps_d`` for a line seen at distance ``d``.

        Parameters
        ----------
        d : float
            The line's seen distance, mm, >= 0.

        Returns
        -------
        float
            ``eps_d = line_d + line_d_relative * d`` of (4.28), mm.

        Raises
        ------
        ValueError
            If ``d`` is not a finite number >= 0, or the tolerance overflows.
        """
        return v.finite_result(self.line_d + self.line_d_relative
                               * v.positive_scalar("d", d, allow_zero=True),
                               "the tolerance eps_d", d=d)

    def landmark_distance(self, distance: float) -> float:
        """The distance tolerance for a landmark seen at ``distance``.

        Parameters
        ----------
        distance : float
            The landmark's seen distance, mm, >= 0.

        Returns
        -------
        float
            ``eps_d = landmark_d + landmark_d_relative * distance`` of (4.12), mm.

        Raises
        ------
        ValueError
            If ``distance`` is not a finite number >= 0, or the tolerance overflows.
        """
        return v.finite_result(self.landmark_d + self.landmark_d_relative
                               * v.positive_scalar("distance", distance, allow_zero=True),
                               "the tolerance eps_d", distance=distance)

    def scaled(self, factor: float) -> "Tolerances":
        """All tolerances times ``factor > 0`` (they then span ``factor * k_sigma`` sigmas).

        Parameters
        ----------
        factor : float
            The scale factor, > 0.

        Returns
        -------
        Tolerances
            Every field, ``k_sigma`` included, times ``factor``.

        Raises
        ------
        ValueError
            If ``factor`` is not > 0, or scales a tolerance out of the float range.
        """
        f = v.positive_scalar("factor", factor)
        try:
            return Tolerances(self.line_d * f, self.line_d_relative * f, self.line_beta * f,
                              self.line_t * f, self.landmark_d * f, self.landmark_d_relative * f,
                              self.landmark_beta * f, self.k_sigma * f)
        except ValueError as exc:             # overflow to inf, or underflow to 0
            raise ValueError(f"factor = {f!r} scales the tolerances out of the float range: "
                             f"{exc}") from None

    def as_array(self) -> Array:
        """The tolerances as one vector, the order the compiled kernels read.

        ``(line_d, line_d_relative, line_beta, line_t, landmark_d, landmark_d_relative,
        landmark_beta)``.

        Returns
        -------
        numpy.ndarray, shape (7,)
            The seven tolerances (mm, fractions, rad), without ``k_sigma``.
        """
        return np.array([self.line_d, self.line_d_relative, self.line_beta, self.line_t,
                         self.landmark_d, self.landmark_d_relative, self.landmark_beta])


# ====================================================================== packed percepts

#: row kind of a line percept in :func:`pack_percepts`
LINE = 0
#: row kind of a landmark percept in :func:`pack_percepts`
LANDMARK = 1


def pack_percepts(percepts: "Sequence[Percept]",
                  colours: "Sequence[str] | Mapping[str, int]") -> Array:
    """The percepts of a frame as one ``(n, 5)`` float array, the input of the compiled kernels.

    Rows are ``(LINE, d, beta, t_min, t_max)`` for a :class:`LinePercept` and ``(LANDMARK,
    distance, bearing, colour index, 0)`` for a :class:`LandmarkPercept`, the colour index
    into ``colours`` (a field's :attr:`~worldmodel.core.field.Field.colours`, or a mapping colour
    -> index built from it once). The values are the percepts' own (already validated)
    numbers.

    Parameters
    ----------
    percepts : sequence of LinePercept or LandmarkPercept
        The frame's percepts.
    colours : sequence of str or mapping of str to int
        The field's colour names (their positions are the indices), or a mapping colour ->
        index (>= 0).

    Returns
    -------
    numpy.ndarray, shape (n, 5)
        One row per percept, in the order of ``percepts`` (mm, rad; kinds :data:`LINE`,
        :data:`LANDMARK`).

    Raises
    ------
    ValueError
        Naming ``percepts[i]`` if an item is not a percept or its colour is not in ``colours``.
    """
    if isinstance(colours, Mapping):
        index = colours
    else:
        index = {v.text(f"colours[{i}]", c): i for i, c in enumerate(
            v.sequence("colours", colours, "a sequence of colour names"))}
    if type(percepts) is not list and type(percepts) is not tuple:
        percepts = v.sequence("percepts", percepts, "a sequence of percepts")
    rows: list[float] = []
    for i, p in enumerate(percepts):
        t = p.__class__
        if t is LinePercept or (t is not LandmarkPercept and isinstance(p, LinePercept)):
            rows.extend((0.0, p.d, p.beta, p.t_min, p.t_max))
        elif t is LandmarkPercept or isinstance(p, LandmarkPercept):
            c = index.get(p.colour)
            if c is None:
                raise ValueError(f"percepts[{i}].colour must be one of colours {list(index)}, "
                                 f"got {p.colour!r}")
            if type(c) is not int:
                c = v.integer(f"colours[{p.colour!r}]", c, minimum=0)
            rows.extend((1.0, p.distance, p.bearing, float(c), 0.0))
        else:
            raise ValueError(f"percepts[{i}] must be a LinePercept or a LandmarkPercept, got "
                             f"{type(p).__name__}")
    return np.fromiter(rows, float, len(rows)).reshape(-1, 5)
