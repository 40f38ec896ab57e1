r"""The soccer fields of chapter 4 as data, and the geometry of line landmarks (thesis §4.1.2).

Two fields are provided, each with every dimension in one place and its source:

* :data:`SPL_2010` -- the Standard Platform League field of 2010/2011 (Nao): field lines
  6000 x 4000 mm, carpet 6700 x 4700 mm, penalty areas, the centre circle (r = 600 mm) as
  line segments, goals 1400 mm wide whose posts are the point landmarks.
* :data:`AIBO_2005` -- the four-legged (Aibo) field with its four coloured pylon landmarks.

The thesis prints no field dimensions. The SPL numbers are those of the SPL rule book
2010 as stated in this book's chapter-4 issue; the Aibo numbers follow the four-legged
rule book 2005 as described by the Bowdoin robotics lab (field 5400 x 4000 mm, beacons on
the side edges 1350 mm from the halfway line, goals 800 mm wide, penalty area 650 x 1300 mm,
centre circle 360 mm in diameter). Both are recorded in :attr:`Field.source`.

Coordinates: the origin is the centre spot, x points along the field (towards the
*yellow* goal), y to the left, angles counter-clockwise from +x (so a robot at pose
``(x, y, alpha)`` looks along ``(cos alpha, sin alpha)``).

Line landmarks
--------------
A line landmark is the segment ``(d, beta, t_min, t_max)`` of (4.14)-(4.16):

.. math:: g_L(t) = d\,\eta(\beta) + t\,\nu(\beta),\quad
          \eta(\beta) = (-\sin\beta, \cos\beta)^T,\quad \nu(\beta) = (\cos\beta, \sin\beta)^T,

the segment being ``{g_L(t) | t in [t_min, t_max]}``. :meth:`LineLandmark.local` gives the
landmark as a robot at ``(x, y, alpha)`` sees it, (4.18)-(4.27), with one convention and
one correction (see the book's errata page):

* (4.20) is printed as :math:`\pi/2 + \alpha - \alpha_L`. In the thesis' own
  parametrisation (4.14)/(4.15) the seen line has the direction angle
  :math:`\beta_L - \alpha` (plus pi on the far side, ``s = sign(g_0) = -1``, so that
  ``d' >= 0``): both angles enter with the opposite sign, and the printed form adds a further
  pi/2 (it is :math:`\pi/2 - (\beta_L - \alpha)`). This package's *convention* is the
  bearing of the foot ``q`` of the robot's perpendicular on the line,
  :math:`\beta_L + s\,\pi/2 - \alpha` -- the direction angle plus pi/2;
* (4.22)/(4.23), the correction: they multiply by ``sign(g^d_t)``, but ``g^d_t = |g_0| >= 0`` (4.19), so the
  printed factor is always +1; the mirroring the text asks for needs ``sign(g_0)``.

The robot-local percept ``(d', beta', t'_min, t'_max)`` is again a line in the form (4.14),
now in robot coordinates, with direction angle ``beta' - pi/2``: its points are
``d' (cos beta', sin beta') + t (sin beta', -cos beta')``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from worldmodel.core import validation as v
from worldmodel.core.geometry import normalize_angle

__all__ = [
    "eta", "nu", "LineLandmark", "PointLandmark", "Field", "SPL_2010", "AIBO_2005", "FIELDS",
    "get_field", "local_line_points", "MAX_FIELD_SIZE", "COLOUR_NAMES", "landmark_colour",
]

Array = NDArray[np.float64]

#: The largest dimension, in mm, of a :class:`Field` (and how far from the centre its lines and
#: landmarks may lie): 1 km. A field is a few metres across; the bound keeps the poses, boxes
#: and particles of the locators far from floating-point overflow.
MAX_FIELD_SIZE = 1e6

#: The colour words a landmark's colour is made of: one of them (``"yellow"``, a goal post)
#: or several joined by ``"-"`` (``"pink-blue"``, a pylon's colour pair, top first). A colour
#: that is none of these (``"bogus"``, ``"1.5"``) is refused where a landmark or a landmark
#: percept is made, not only when a field is asked for it.
COLOUR_NAMES = ("yellow", "blue", "pink", "green", "orange", "white", "red", "black", "grey",
                "gray", "purple", "cyan", "magenta", "brown", "sky")


def landmark_colour(name: str, value: object) -> str:
    """A landmark colour: a non-empty string of :data:`COLOUR_NAMES` joined by ``"-"``.

    Parameters
    ----------
    name : str
        The argument's name, used in the error message.
    value : object
        The colour to check, e.g. ``"yellow"`` or ``"pink-blue"``.

    Returns
    -------
    str
        ``value``, checked.

    Raises
    ------
    ValueError
        If ``value`` is not a non-empty string, or one of its ``"-"``-separated parts is not
        in :data:`COLOUR_NAMES`.
    """
    colour = v.text(name, value, nonempty=True)
    if not all(part in COLOUR_NAMES for part in colour.split("-")):
        raise ValueError(f"{name} must be a colour of COLOUR_NAMES ({', '.join(COLOUR_NAMES)}) "
                         f"or several joined by '-' (e.g. 'pink-blue'), got {v.show(colour)}")
    return colour


def eta(beta: ArrayLike) -> Array:
    r""":math:`\eta(\beta) = (-\sin\beta, \cos\beta)^T`, the unit normal of (4.15).

    Parameters
    ----------
    beta : array_like
        Direction angle(s) of the line, rad, finite.

    Returns
    -------
    numpy.ndarray, shape beta.shape + (2,)
        The unit normal(s).

    Raises
    ------
    ValueError
        If ``beta`` is not an array of finite real numbers.
    """
    b = v.finite_array("beta", beta)
    return np.stack((-np.sin(b), np.cos(b)), axis=-1)


def nu(beta: ArrayLike) -> Array:
    r""":math:`\nu(\beta) = (\cos\beta, \sin\beta)^T`, the unit direction of (4.15).

    Parameters
    ----------
    beta : array_like
        Direction angle(s) of the line, rad, finite.

    Returns
    -------
    numpy.ndarray, shape beta.shape + (2,)
        The unit direction(s).

    Raises
    ------
    ValueError
        If ``beta`` is not an array of finite real numbers.
    """
    b = v.finite_array("beta", beta)
    return np.stack((np.cos(b), np.sin(b)), axis=-1)


def local_line_points(d: ArrayLike, beta: ArrayLike, t: ArrayLike) -> Array:
    r"""Points, in robot coordinates, of a robot-local line ``(d', beta')`` at parameters ``t``.

    The local line is (4.14) with direction angle ``beta' - pi/2``:
    ``d' (cos beta', sin beta') + t (sin beta', -cos beta')``.

    Parameters
    ----------
    d : array_like
        The distance ``d'`` of the line from the robot, mm, finite.
    beta : array_like
        The bearing ``beta'`` of the line's foot point, rad, finite.
    t : array_like
        The line parameter(s), mm, finite; ``d``, ``beta`` and ``t`` broadcast against each
        other.

    Returns
    -------
    numpy.ndarray, shape (..., 2)
        The points ``(x, y)`` in robot coordinates, mm, of the broadcast shape plus a last
        axis of 2.

    Raises
    ------
    ValueError
        If an argument is not finite, the shapes do not broadcast, or the result overflows.
    """
    d, b, t = v.broadcast(d=v.finite_array("d", d), beta=v.finite_array("beta", beta),
                          t=v.finite_array("t", t))
    with np.errstate(over="ignore", invalid="ignore"):
        out = np.stack((d * np.cos(b) + t * np.sin(b), d * np.sin(b) - t * np.cos(b)), axis=-1)
    return v.finite_result(out, "the points of the line", d=d, beta=b, t=t)


def _poses(x: ArrayLike, y: ArrayLike, alpha: ArrayLike) -> tuple[Array, Array, Array]:
    return v.broadcast(x=v.finite_array("x", x), y=v.finite_array("y", y),  # type: ignore
                       alpha=v.finite_array("alpha", alpha))


def _xy(x: ArrayLike, y: ArrayLike) -> tuple[Array, Array]:
    return v.broadcast(x=v.finite_array("x", x), y=v.finite_array("y", y))  # type: ignore


@dataclass(frozen=True)
class LineLandmark:
    r"""A line landmark ``(d, beta, t_min, t_max)``, thesis (4.14)-(4.16).

    ``beta`` is the direction angle of the line, ``d`` the signed distance of the line from
    the origin along :math:`\eta(\beta)`, ``t_min <= t_max`` the parameters of the ends.
    Build one from its end points with :meth:`from_endpoints`.

    Parameters
    ----------
    d : float
        Signed distance of the line from the origin along :math:`\eta(\beta)`, mm, finite.
    beta : float
        Direction angle of the line, rad, finite (stored as given, not normalised).
    t_min, t_max : float
        Parameters of the ends, mm, finite, ``t_min <= t_max`` (``t_max - t_min`` must not
        overflow).
    name : str, optional
        A name for the line (default ``""``).
    kind : {"straight", "circle"}, optional
        A straight field line or a chord of the centre circle (default ``"straight"``).

    Raises
    ------
    ValueError
        If an argument is out of range or of the wrong type.
    """

    d: float
    beta: float
    t_min: float
    t_max: float
    name: str = ""
    kind: Literal["straight", "circle"] = "straight"

    def __post_init__(self) -> None:
        object.__setattr__(self, "d", v.finite_scalar("d", self.d))
        object.__setattr__(self, "beta", v.finite_scalar("beta", self.beta))
        t0, t1 = v.ordered_pair("t_min", self.t_min, "t_max", self.t_max)
        if not math.isfinite(t1 - t0):
            raise ValueError(f"t_min and t_max are too far apart: t_max - t_min overflows "
                             f"(t_min = {t0!r}, t_max = {t1!r})")
        object.__setattr__(self, "t_min", t0)
        object.__setattr__(self, "t_max", t1)
        v.text("name", self.name)
        v.choice("kind", self.kind, ("straight", "circle"))

    @classmethod
    def from_endpoints(cls, p1: ArrayLike, p2: ArrayLike, name: str = "",
                       kind: Literal["straight", "circle"] = "straight") -> "LineLandmark":
        """The landmark through ``p1`` and ``p2`` with ``beta`` the direction from p1 to p2.

        Parameters
        ----------
        p1, p2 : array_like, shape (2,)
            The end points, mm, finite, distinct.
        name : str, optional
            A name for the line (default ``""``).
        kind : {"straight", "circle"}, optional
            A straight field line or a chord of the centre circle (default ``"straight"``).

        Returns
        -------
        LineLandmark
            The segment from ``p1`` (``t_min``) to ``p2`` (``t_max``).

        Raises
        ------
        ValueError
            If ``p1`` or ``p2`` is not a finite point, they (nearly) coincide, the line's
            parameters overflow, or ``name`` or ``kind`` is invalid.
        """
        a = v.finite_array("p1", p1, ndim=(1,), last=2)
        b = v.finite_array("p2", p2, ndim=(1,), last=2)
        if np.allclose(a, b):
            raise ValueError(f"p1 and p2 must differ, got {v.show(a)} twice")
        with np.errstate(over="ignore", invalid="ignore"):
            beta = math.atan2(b[1] - a[1], b[0] - a[0])
            n, e = nu(beta), eta(beta)
            params = (float(e @ a), float(n @ a), float(n @ b))
        if not (all(map(math.isfinite, params)) and math.isfinite(params[2] - params[1])):
            raise ValueError(f"p1 and p2 are too large: the line's parameters (4.14) overflow "
                             f"(p1 = {v.show(a)}, p2 = {v.show(b)})")
        return cls(params[0], beta, params[1], params[2], name=name, kind=kind)

    @property
    def eta(self) -> Array:
        r"""The unit normal :math:`\eta(\beta)` of the line, shape (2,)."""
        return eta(self.beta)

    @property
    def nu(self) -> Array:
        r"""The unit direction :math:`\nu(\beta)` of the line, shape (2,)."""
        return nu(self.beta)

    @property
    def p0(self) -> Array:
        r"""The foot of the origin's perpendicular, ``p_0 = d eta`` (figure 4.2)."""
        return self.d * self.eta

    @property
    def length(self) -> float:
        """The length of the segment, ``t_max - t_min``, mm."""
        return self.t_max - self.t_min

    def point(self, t: ArrayLike) -> Array:
        r""":math:`g_L(t) = d\eta + t\nu` (4.14), for scalar or array ``t``.

        Parameters
        ----------
        t : array_like
            The line parameter(s), mm, finite.

        Returns
        -------
        numpy.ndarray, shape t.shape + (2,)
            The point(s) of the line, mm.

        Raises
        ------
        ValueError
            If ``t`` is not finite or the result overflows.
        """
        tt = v.finite_array("t", t)
        with np.errstate(over="ignore", invalid="ignore"):
            out = self.d * self.eta + tt[..., None] * self.nu
        return v.finite_result(out, "g_L(t) (4.14)", t=tt)

    @property
    def endpoints(self) -> Array:
        """``[[p1], [p2]]`` = ``g_L(t_min), g_L(t_max)`` (4.16)."""
        return self.point(np.array([self.t_min, self.t_max]))

    @property
    def is_axis_parallel(self) -> bool:
        """True if the line runs along x or y (then its constraint boxes are exact)."""
        c, s = abs(math.cos(self.beta)), abs(math.sin(self.beta))
        return bool(min(c, s) < 1e-12)

    # ---------------------------------------------------------------- (4.18)-(4.27)

    def signed_distance(self, x: ArrayLike, y: ArrayLike) -> Array:
        r""":math:`g_0(x, y) = d_L - \eta_L^T (x, y)^T` (4.18).

        Positive when the robot is on the same side of the line as the origin (for d > 0).

        Parameters
        ----------
        x, y : array_like
            The robot's position(s), mm, finite, of broadcastable shapes.

        Returns
        -------
        numpy.ndarray
            The signed distance(s) :math:`g_0`, mm, of the broadcast shape (a numpy scalar for
            scalar input).

        Raises
        ------
        ValueError
            If ``x`` or ``y`` is not finite, the shapes do not broadcast, or the result
            overflows.
        """
        xx, yy = _xy(x, y)
        e = self.eta
        with np.errstate(over="ignore", invalid="ignore"):
            out = self.d - (e[0] * xx + e[1] * yy)
        return v.finite_result(out, "g_0 (4.18)", x=xx, y=yy)

    def projection(self, x: ArrayLike, y: ArrayLike) -> Array:
        r"""The foot ``q = g_L(nu_L^T (x, y)^T)`` of the robot's perpendicular (4.21).

        Parameters
        ----------
        x, y : array_like
            The robot's position(s), mm, finite, of broadcastable shapes.

        Returns
        -------
        numpy.ndarray, shape (..., 2)
            The foot point(s) ``q`` on the (infinite) line, mm: the broadcast shape plus a last
            axis of 2.

        Raises
        ------
        ValueError
            If ``x`` or ``y`` is not finite, the shapes do not broadcast, or the foot point
            overflows.
        """
        xx, yy = _xy(x, y)
        n = self.nu
        with np.errstate(over="ignore", invalid="ignore"):
            u = n[0] * xx + n[1] * yy
        try:
            return self.point(v.finite_result(u, "nu^T p (4.21)", x=xx, y=yy))
        except ValueError:
            raise ValueError(f"x = {v.show(xx)}, y = {v.show(yy)} are too large: the foot "
                             "point (4.21) overflows") from None

    def local(self, x: ArrayLike, y: ArrayLike, alpha: ArrayLike
              ) -> tuple[Array, Array, Array, Array]:
        r"""The landmark seen from pose ``(x, y, alpha)``: ``(d', beta', t'_min, t'_max)``.

        (4.24)-(4.27) with (4.19), this package's convention for (4.20) (the bearing of the
        foot of the perpendicular) and the corrected (4.22)/(4.23):

        .. math::
            d' = |g_0|,\quad \beta' = \beta_L + s\frac{\pi}{2} - \alpha,

        .. math::
            t'_{0,1} = s\,(t^L_{\min,\max} - \nu_L^T p),\quad s = \mathrm{sign}(g_0)

        (``s = +1`` for ``g_0 = 0``); ``beta'`` is normalised to (-pi, pi]. Vectorised over
        poses (broadcasting).

        Parameters
        ----------
        x, y : array_like
            The robot's position(s), mm, finite.
        alpha : array_like
            The robot's heading(s), rad, finite; ``x``, ``y`` and ``alpha`` broadcast against
            each other.

        Returns
        -------
        d : numpy.ndarray
            The distance ``d' = |g_0|`` of the line from the robot, mm, >= 0.
        beta : numpy.ndarray
            The bearing ``beta'`` of the foot point in the robot frame, rad, in (-pi, pi].
        t_min, t_max : numpy.ndarray
            The parameters ``t'_min <= t'_max`` of the seen ends, mm. All four are of the
            broadcast shape (numpy scalars or 0-d arrays for scalar input).

        Raises
        ------
        ValueError
            If an argument is not finite, the shapes do not broadcast, or the result
            overflows.
        """
        xx, yy, aa = _poses(x, y, alpha)
        g0 = self.signed_distance(xx, yy)
        s = np.where(g0 >= 0, 1.0, -1.0)
        n = self.nu
        with np.errstate(over="ignore", invalid="ignore"):
            u = n[0] * xx + n[1] * yy
            t0 = s * (self.t_min - u)
            t1 = s * (self.t_max - u)
        v.finite_result((t0, t1), "the seen ends t' (4.22)/(4.23)", x=xx, y=yy)
        beta_p = normalize_angle(self.beta + s * (math.pi / 2) - aa)
        return np.abs(g0), np.asarray(beta_p, dtype=float), np.minimum(t0, t1), np.maximum(t0, t1)

    def local_printed(self, x: ArrayLike, y: ArrayLike, alpha: ArrayLike
                      ) -> tuple[Array, Array, Array, Array]:
        r"""(4.19)-(4.27) exactly as printed.

        ``beta' = pi/2 + alpha - alpha_L`` (4.20) and the factor ``sign(g^d_t) = sign(|g_0|)``
        in (4.22)/(4.23). Kept for the errata page.

        Parameters
        ----------
        x, y : array_like
            The robot's position(s), mm, finite.
        alpha : array_like
            The robot's heading(s), rad, finite; ``x``, ``y`` and ``alpha`` broadcast against
            each other.

        Returns
        -------
        d : numpy.ndarray
            ``d' = |g_0|``, mm, >= 0.
        beta : numpy.ndarray
            ``beta'`` as printed in (4.20), rad, not normalised.
        t_min, t_max : numpy.ndarray
            The printed ``t'`` of (4.22)/(4.23), sorted so that ``t_min <= t_max``, mm. All four
            are of the broadcast shape (numpy scalars or 0-d arrays for scalar input).

        Raises
        ------
        ValueError
            If an argument is not finite, the shapes do not broadcast, or the result
            overflows.
        """
        xx, yy, aa = _poses(x, y, alpha)
        gd = np.abs(self.signed_distance(xx, yy))
        s = np.sign(gd)
        n = self.nu
        with np.errstate(over="ignore", invalid="ignore"):
            u = n[0] * xx + n[1] * yy
            t0 = s * (self.t_min - u)
            t1 = s * (self.t_max - u)
            beta_p = math.pi / 2 + aa - self.beta
        v.finite_result((t0, t1, beta_p), "(4.19)-(4.27) as printed", x=xx, y=yy, alpha=aa)
        return gd, np.asarray(beta_p, dtype=float), np.minimum(t0, t1), np.maximum(t0, t1)


@dataclass(frozen=True)
class PointLandmark:
    """A point landmark on the field: a pylon (Aibo field) or a goal post (SPL field).

    ``name`` identifies the landmark uniquely; ``colour`` is what a robot can tell apart
    (a goal's two posts share a colour, each pylon's colour pair is unique); ``height`` (mm)
    is the top of the object above the ground.

    Parameters
    ----------
    name : str
        The landmark's unique name, non-empty.
    x, y : float
        The position on the field, mm, finite.
    kind : {"pylon", "post"}
        A pylon (Aibo field) or a goal post (SPL field).
    colour : str
        The colour (or colour pair) a robot sees: one of :data:`COLOUR_NAMES` or several
        joined by ``"-"`` (``"pink-blue"``).
    height : float
        The top of the object above the ground, mm, > 0.

    Raises
    ------
    ValueError
        If an argument is out of range or of the wrong type.
    """

    name: str
    x: float
    y: float
    kind: Literal["pylon", "post"]
    colour: str
    height: float

    def __post_init__(self) -> None:
        v.text("name", self.name, nonempty=True)
        object.__setattr__(self, "x", v.finite_scalar("x", self.x))
        object.__setattr__(self, "y", v.finite_scalar("y", self.y))
        v.choice("kind", self.kind, ("pylon", "post"))
        landmark_colour("colour", self.colour)
        object.__setattr__(self, "height", v.positive_scalar("height", self.height))

    @property
    def position(self) -> Array:
        """The position ``(x, y)``, mm, as an array of shape (2,)."""
        return np.array([self.x, self.y])


@dataclass(frozen=True, repr=False)
class Field:
    """A soccer field: its lines, point landmarks and the region a robot can stand on.

    Parameters
    ----------
    name : str
        The field's name.
    length, width : float
        Outer field lines, mm, > 0 and <= :data:`MAX_FIELD_SIZE` (the lines run at
        ``x = +-length/2`` and ``y = +-width/2``).
    carpet_length, carpet_width : float
        The carpet, mm, > 0 and <= :data:`MAX_FIELD_SIZE`: the pose domain of the localization.
    lines : sequence of LineLandmark
        The line landmarks, within :data:`MAX_FIELD_SIZE` of the centre (stored as a tuple).
    landmarks : sequence of PointLandmark
        Pylons or goal posts, within :data:`MAX_FIELD_SIZE` of the centre (stored as a tuple).
    line_width : float
        Painted width of the lines, mm, > 0 and <= :data:`MAX_FIELD_SIZE` (for drawing only).
    centre_circle_radius : float
        Radius of the centre circle, mm, >= 0 and <= :data:`MAX_FIELD_SIZE`.
    circle_segments : int
        Number of the short segments (chords) that make up the centre circle in ``lines``,
        >= 0.
    goal_width : float
        Width of a goal, mm, > 0 and <= :data:`MAX_FIELD_SIZE`.
    penalty_depth, penalty_width : float
        Depth (along x) and width (along y) of a penalty area, mm, > 0 and
        <= :data:`MAX_FIELD_SIZE`.
    source : dict of str to str, optional
        Where each number comes from (default: empty).

    Raises
    ------
    ValueError
        If an argument is out of range or of the wrong type.

    Attributes
    ----------
    length, width
        Outer field lines, mm (the lines run at ``x = +-length/2`` and ``y = +-width/2``).
    carpet_length, carpet_width
        The carpet, mm: the pose domain of the localization is
        ``[-carpet_length/2, carpet_length/2] x [-carpet_width/2, carpet_width/2] x [-pi, pi]``.
    lines
        The line landmarks (the centre circle as :attr:`circle_segments` short segments).
    landmarks
        Pylons or goal posts.
    line_width
        Painted width of the lines, mm (for drawing only).
    source
        Where each number comes from.
    """

    name: str
    length: float
    width: float
    carpet_length: float
    carpet_width: float
    lines: tuple[LineLandmark, ...]
    landmarks: tuple[PointLandmark, ...]
    line_width: float
    centre_circle_radius: float
    circle_segments: int
    goal_width: float
    penalty_depth: float
    penalty_width: float
    source: dict[str, str] = field(default_factory=dict)

    def __repr__(self) -> str:
        # short, so that signatures with a field as default stay readable (help(World))
        return (f"Field({self.name!r}: {self.length:g} x {self.width:g} mm, "
                f"{len(self.lines)} lines, {len(self.landmarks)} landmarks)")

    def __post_init__(self) -> None:
        v.text("name", self.name)
        for name in ("length", "width", "carpet_length", "carpet_width", "line_width",
                     "centre_circle_radius", "goal_width", "penalty_depth", "penalty_width"):
            value = v.positive_scalar(name, getattr(self, name),
                                      allow_zero=name == "centre_circle_radius")
            if value > MAX_FIELD_SIZE:
                raise ValueError(f"{name} must be <= MAX_FIELD_SIZE = {MAX_FIELD_SIZE:g} mm (a "
                                 f"field is a few metres across), got {value!r}")
            object.__setattr__(self, name, value)
        object.__setattr__(self, "circle_segments",
                           v.integer("circle_segments", self.circle_segments, minimum=0))
        lines = tuple(v.sequence("lines", self.lines, "a sequence of LineLandmark"))
        for i, ln in enumerate(lines):
            v.instance(f"lines[{i}]", ln, LineLandmark)
            if np.any(np.abs(ln.endpoints) > MAX_FIELD_SIZE):
                raise ValueError(f"lines[{i}] must lie within MAX_FIELD_SIZE = "
                                 f"{MAX_FIELD_SIZE:g} mm of the centre, got {ln!r}")
        marks = tuple(v.sequence("landmarks", self.landmarks, "a sequence of PointLandmark"))
        for i, lm in enumerate(marks):
            v.instance(f"landmarks[{i}]", lm, PointLandmark)
            if max(abs(lm.x), abs(lm.y)) > MAX_FIELD_SIZE:
                raise ValueError(f"landmarks[{i}] must lie within MAX_FIELD_SIZE = "
                                 f"{MAX_FIELD_SIZE:g} mm of the centre, got {lm!r}")
        object.__setattr__(self, "lines", lines)
        object.__setattr__(self, "landmarks", marks)
        if not isinstance(self.source, dict) or not all(
                isinstance(k, str) and isinstance(x, str) for k, x in self.source.items()):
            raise ValueError(f"source must be a dict of strings, got {v.show(self.source)}")

    @property
    def domain(self) -> tuple[Array, Array]:
        """``(lower, upper)`` of the pose domain ``(x, y, alpha)`` (the carpet x [-pi, pi])."""
        hx, hy = self.carpet_length / 2, self.carpet_width / 2
        return np.array([-hx, -hy, -math.pi]), np.array([hx, hy, math.pi])

    @property
    def segments(self) -> Array:
        """All lines as an ``(L, 2, 2)`` array of end points (for drawing and the MCPF)."""
        return np.array([ln.endpoints for ln in self.lines])

    def landmark(self, name: str) -> PointLandmark:
        """The point landmark called ``name``.

        Parameters
        ----------
        name : str
            The landmark's name, e.g. ``"blue post left"``.

        Returns
        -------
        PointLandmark
            The landmark of that name.

        Raises
        ------
        ValueError
            If ``name`` is not a string or no landmark of the field has that name.
        """
        v.text("name", name)
        for lm in self.landmarks:
            if lm.name == name:
                return lm
        names = ", ".join(lm.name for lm in self.landmarks)
        raise ValueError(f"name must be one of the landmarks of {self.name} ({names}), "
                         f"got {name!r}")

    def landmarks_of_colour(self, colour: str) -> tuple[PointLandmark, ...]:
        """Every landmark a robot that sees ``colour`` might be looking at.

        Parameters
        ----------
        colour : str
            A landmark colour, one of :attr:`colours`.

        Returns
        -------
        tuple of PointLandmark
            The landmarks of that colour (at least one).

        Raises
        ------
        ValueError
            If ``colour`` is not a string or no landmark has that colour.
        """
        v.text("colour", colour)
        out = tuple(lm for lm in self.landmarks if lm.colour == colour)
        if not out:
            colours = sorted({lm.colour for lm in self.landmarks})
            raise ValueError(f"colour must be one of {colours}, got {colour!r}")
        return out

    @property
    def colours(self) -> tuple[str, ...]:
        """The distinct landmark colours, sorted: a colour's index here is how the compiled
        kernels (and :func:`worldmodel.localization.percepts.pack_percepts`) name it."""
        return tuple(sorted({lm.colour for lm in self.landmarks}))

    def landmark_table(self) -> Array:
        """The point landmarks as an ``(m, 3)`` array ``(x, y, colour index)``.

        The colour index is into :attr:`colours`; this is the map the compiled kernels read.

        Returns
        -------
        numpy.ndarray, shape (m, 3)
            One row ``(x, y, colour index)`` per landmark (x, y in mm), in the order of
            :attr:`landmarks`; shape (0, 3) for a field without landmarks.
        """
        cols = self.colours
        return np.array([[lm.x, lm.y, float(cols.index(lm.colour))] for lm in self.landmarks],
                        dtype=float).reshape(-1, 3)

    def contains(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.bool_]:
        """Whether positions lie on the carpet.

        Parameters
        ----------
        x, y : array_like
            The position(s), mm, finite, of broadcastable shapes.

        Returns
        -------
        numpy.ndarray of bool
            True where ``|x| <= carpet_length/2`` and ``|y| <= carpet_width/2`` (boundary
            included), of the broadcast shape (a numpy bool for scalar input).

        Raises
        ------
        ValueError
            If ``x`` or ``y`` is not finite or the shapes do not broadcast.
        """
        xx, yy = _xy(x, y)
        return (np.abs(xx) <= self.carpet_length / 2) & (np.abs(yy) <= self.carpet_width / 2)


def _rect_lines(x0: float, x1: float, y0: float, y1: float, prefix: str,
                sides: tuple[str, ...] = ("bottom", "right", "top", "left")
                ) -> list[LineLandmark]:
    corners = {"bottom": ((x0, y0), (x1, y0)), "right": ((x1, y0), (x1, y1)),
               "top": ((x0, y1), (x1, y1)), "left": ((x0, y0), (x0, y1))}
    return [LineLandmark.from_endpoints(*corners[s], name=f"{prefix} {s}") for s in sides]


def _circle_lines(r: float, n: int) -> list[LineLandmark]:
    ang = np.linspace(0.0, 2 * math.pi, n + 1)
    pts = r * np.stack((np.cos(ang), np.sin(ang)), axis=-1)
    return [LineLandmark.from_endpoints(pts[i], pts[i + 1], name=f"centre circle {i}",
                                        kind="circle") for i in range(n)]


def _make_field(name: str, length: float, width: float, carpet_length: float,
                carpet_width: float, goal_width: float, penalty_depth: float,
                penalty_width: float, radius: float, n_circle: int, line_width: float,
                landmarks: tuple[PointLandmark, ...], source: dict[str, str]) -> Field:
    hx, hy = length / 2, width / 2
    lines = _rect_lines(-hx, hx, -hy, hy, "boundary")
    lines.append(LineLandmark.from_endpoints((0.0, -hy), (0.0, hy), name="halfway line"))
    py = penalty_width / 2
    for sign, goal in ((-1.0, "blue"), (1.0, "yellow")):
        front = sign * (hx - penalty_depth)
        lines.append(LineLandmark.from_endpoints((front, -py), (front, py),
                                                 name=f"penalty {goal} front"))
        x_in, x_out = sorted((front, sign * hx))
        lines.append(LineLandmark.from_endpoints((x_in, -py), (x_out, -py),
                                                 name=f"penalty {goal} right"))
        lines.append(LineLandmark.from_endpoints((x_in, py), (x_out, py),
                                                 name=f"penalty {goal} left"))
    lines.extend(_circle_lines(radius, n_circle))
    return Field(name=name, length=length, width=width, carpet_length=carpet_length,
                 carpet_width=carpet_width, lines=tuple(lines), landmarks=landmarks,
                 line_width=line_width, centre_circle_radius=radius,
                 circle_segments=n_circle, goal_width=goal_width,
                 penalty_depth=penalty_depth, penalty_width=penalty_width, source=source)


def _posts(hx: float, goal_width: float, height: float) -> tuple[PointLandmark, ...]:
    g = goal_width / 2
    return (
        PointLandmark("blue post left", -hx, -g, "post", "blue", height),
        PointLandmark("blue post right", -hx, g, "post", "blue", height),
        PointLandmark("yellow post left", hx, g, "post", "yellow", height),
        PointLandmark("yellow post right", hx, -g, "post", "yellow", height),
    )


#: The SPL field of 2010/2011 (Nao).
SPL_2010 = _make_field(
    "SPL 2010", length=6000.0, width=4000.0, carpet_length=6700.0, carpet_width=4700.0,
    goal_width=1400.0, penalty_depth=600.0, penalty_width=2200.0, radius=600.0,
    n_circle=16, line_width=50.0, landmarks=_posts(3000.0, 1400.0, 800.0),
    source={
        "lines": "SPL rule book 2010: field lines 6000 x 4000 mm, 50 mm wide",
        "carpet": "6700 x 4700 mm as specified for this book (issue 5)",
        "penalty area": "SPL rule book 2010: 600 x 2200 mm",
        "centre circle": "SPL rule book 2010: r = 600 mm; drawn as 16 chords here",
        "goals": "SPL rule book 2010: posts 1400 mm apart (inner width), 800 mm high; "
                 "the posts are taken as points on the goal lines",
        "thesis": "the thesis prints no field dimensions",
    },
)

#: The four-legged (Aibo) field with its four pylon landmarks.
AIBO_2005 = _make_field(
    "Four-legged 2005", length=5400.0, width=4000.0, carpet_length=5400.0,
    carpet_width=4000.0, goal_width=800.0, penalty_depth=650.0, penalty_width=1300.0,
    radius=180.0, n_circle=8, line_width=25.0,
    landmarks=(
        PointLandmark("pylon yellow-pink", 1350.0, 2000.0, "pylon", "yellow-pink", 400.0),
        PointLandmark("pylon pink-yellow", 1350.0, -2000.0, "pylon", "pink-yellow", 400.0),
        PointLandmark("pylon blue-pink", -1350.0, 2000.0, "pylon", "blue-pink", 400.0),
        PointLandmark("pylon pink-blue", -1350.0, -2000.0, "pylon", "pink-blue", 400.0),
    ),
    source={
        "lines": "four-legged rule book 2005 as described by the Bowdoin robotics lab: "
                 "5400 x 4000 mm, lines 25 mm wide (field walls at the boundary)",
        "pylons": "beacons on the side edges, 1350 mm from the halfway line, top at 400 mm",
        "penalty area": "650 x 1300 mm",
        "centre circle": "diameter 360 mm; drawn as 8 chords here",
        "goals": "800 mm wide (the goals are not used as landmarks on this field here)",
        "thesis": "the thesis prints no field dimensions",
    },
)

FIELDS = {"spl": SPL_2010, "aibo": AIBO_2005}


def get_field(key: str) -> Field:
    """``"spl"`` (:data:`SPL_2010`) or ``"aibo"`` (:data:`AIBO_2005`).

    Parameters
    ----------
    key : str
        ``"spl"`` or ``"aibo"``.

    Returns
    -------
    Field
        The field of that key in :data:`FIELDS`.

    Raises
    ------
    ValueError
        If ``key`` is not one of the keys of :data:`FIELDS`.
    """
    v.text("key", key)
    try:
        return FIELDS[key]
    except KeyError:
        raise ValueError(f"key must be one of {sorted(FIELDS)}, got {key!r}") from None
