r"""Synthetic camera images for the experiments of thesis §2.4: what a robot's camera sees.

The thesis evaluates the reference-object methods of §2.2 on images of real robots (figs. 2.1,
2.7, 2.14-2.19). This book has no robots, so :func:`render` draws those images: from the
camera's *true* pose (a :class:`~worldmodel.vision.camera.Camera` of
:mod:`worldmodel.vision.robots`, at the robot's resolution) it paints a :class:`Scene` -- green
carpet, white field lines (:mod:`worldmodel.core.field`), a 20 x 20 cm calibration grid, an
orange ball, yellow and blue goals with posts and a crossbar, other robots as dark boxes -- and
returns the image with its ground truth (:class:`Truth`: the pixel positions of the ball, the
corners, the post tops and feet, the other robots' foot points, and whether each is in view).

How it draws
------------
Every object is a set of polygons (the ball a projected ellipse) in robot coordinates. A
polygon is taken into camera coordinates with the package's camera model ((2.8) via
:meth:`Camera.to_camera <worldmodel.vision.camera.Camera.to_camera>`), **clipped at a near plane in
front of the optical centre** (so geometry behind the camera is cut, not mirrored), projected
with the pinhole model of (2.1)/(2.10) and filled with OpenCV (``cv2.fillPoly``, sub-pixel
vertices) on a canvas ``supersample`` times the camera's resolution; the canvas is then
averaged down (``cv2.INTER_AREA``), which anti-aliases every edge. The ground plane ends at the
camera's horizon line (§2.1.3): above it the image shows a wall, below it the floor, the carpet
and the lines; objects are painted far to near (no other occlusion handling). The ball is the
exact image of a sphere: the tangent cone of the optical centre cut by the image plane, an
ellipse (a circle only on the optical axis). Optional motion blur (a line kernel of ``blur``
pixels) and Gaussian sensor noise (``noise`` grey levels, from the ``rng``) follow.

Pixels: ``(u, v)`` with ``u`` to the right and ``v`` down; the image spans
``[0, width] x [0, height]`` (the camera module's convention), so the pixel in row ``i`` and
column ``j`` covers ``[j, j + 1] x [i, i + 1]`` and its centre is ``(j + 0.5, i + 0.5)``.
Images are RGB ``uint8`` arrays of shape ``(height, width, 3)``.

Coordinates: the scene is given in *field* (world) coordinates, x and y on the ground, in mm;
``render(..., pose=Pose2D(x, y, alpha))`` places the robot (the origin of its frame, the point
below the camera) on the field. The ground truth is in the robot frame (x forward, y left).

OpenCV (``opencv-python-headless``, pinned in the project's ``requirements.txt``) is imported
when a function needs it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from worldmodel.core import validation as v
from worldmodel.vision.camera import Camera
from worldmodel.vision.opencv import cv2_module as _cv2
from worldmodel.core.field import MAX_FIELD_SIZE, Field
from worldmodel.core.geometry import Pose2D, rot_2d

__all__ = [
    "COLOURS", "Strip", "Ball", "Goal", "Robot", "Grid", "Scene", "PointTruth", "BallTruth",
    "PostTruth", "RobotTruth", "LineTruth", "Truth", "Rendering", "render", "ground_to_robot",
    "MAX_CANVAS_PIXELS", "NEAR_PLANE",
]

Array = NDArray[np.float64]

#: The colours of the scene (RGB, 0-255). The detectors of :mod:`worldmodel.vision.detection` do not
#: read this table: they segment by hue, saturation and brightness ranges.
COLOURS: dict[str, tuple[int, int, int]] = {
    "wall": (138, 148, 166),        # above the horizon: a bluish grey wall
    "floor": (128, 116, 104),       # the ground off the carpet
    "carpet": (46, 140, 62),
    "white": (242, 242, 242),       # field lines, the calibration grid
    "orange": (250, 112, 24),       # the ball
    "yellow": (236, 206, 32),
    "blue": (28, 78, 212),
    "robot top": (78, 78, 84),
    "robot front": (50, 50, 55),
    "robot side": (38, 38, 43),
}

#: The largest canvas :func:`render` draws on (camera pixels times ``supersample**2``).
MAX_CANVAS_PIXELS = 40_000_000

#: Polygons are clipped at this distance (mm) in front of the optical centre, along the
#: optical axis, before they are projected (geometry behind the camera is cut away).
NEAR_PLANE = 1.0


# =========================================================================== the scene


def _ground_xy(name: str, value: ArrayLike) -> tuple[float, float]:
    p = v.finite_array(name, value, shape=(2,))
    if np.any(np.abs(p) > MAX_FIELD_SIZE):
        raise ValueError(f"{name} must lie within MAX_FIELD_SIZE = {MAX_FIELD_SIZE:g} mm of the "
                         f"origin, got {v.show(p)}")
    return float(p[0]), float(p[1])


def _length(name: str, value: Any, hi: float = 1e5) -> float:
    x = v.positive_scalar(name, value)
    if x > hi:
        raise ValueError(f"{name} must be at most {hi:g} mm, got {x!r}")
    return x


@dataclass(frozen=True)
class Strip:
    """A white line on the ground: the strip of ``width`` mm around a segment.

    The strip of ``width`` mm around the segment from ``start`` to ``end`` (field coordinates,
    mm), extended by half the width at both ends so that two strips meeting at a corner fill
    it. The *centreline* is the line landmark of (4.14).

    Parameters
    ----------
    start, end : tuple of float
        The centreline's ends ``(x, y)`` in field coordinates, mm, within ``MAX_FIELD_SIZE`` of
        the origin; they must differ.
    width : float, optional
        The strip's width, mm, in (0, 1e4]; 50 by default.

    Raises
    ------
    ValueError
        If a field is out of range or ``start`` and ``end`` coincide.
    """

    start: tuple[float, float]
    end: tuple[float, float]
    width: float = 50.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _ground_xy("start", self.start))
        object.__setattr__(self, "end", _ground_xy("end", self.end))
        object.__setattr__(self, "width", _length("width", self.width, 1e4))
        if math.dist(self.start, self.end) < 1e-6:
            raise ValueError(f"start and end must differ, got {self.start!r} twice")

    @property
    def corners(self) -> Array:
        """The strip's four corners ``(4, 2)`` on the ground (field coordinates)."""
        a, b = np.array(self.start), np.array(self.end)
        e = (b - a) / np.linalg.norm(b - a)
        n = np.array([-e[1], e[0]])
        h = self.width / 2
        return np.array([a - h * e + h * n, b + h * e + h * n, b + h * e - h * n,
                         a - h * e - h * n])


@dataclass(frozen=True)
class Ball:
    """A ball of ``radius`` mm lying on the ground at ``(x, y)`` (field coordinates).

    Its centre is at height ``radius``. The Aibo ball of fig. 2.11 has radius 45 mm.

    Parameters
    ----------
    x, y : float
        The ball's position on the ground in field coordinates, mm, within
        ``MAX_FIELD_SIZE`` of the origin.
    radius : float, optional
        The ball's radius, mm, in (0, 1e4]; 45 by default.

    Raises
    ------
    ValueError
        If a field is not finite or out of range.
    """

    x: float
    y: float
    radius: float = 45.0

    def __post_init__(self) -> None:
        x, y = _ground_xy("(x, y)", (v.finite_scalar("x", self.x), v.finite_scalar("y", self.y)))
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "y", y)
        object.__setattr__(self, "radius", _length("radius", self.radius, 1e4))

    @property
    def centre(self) -> Array:
        """The ball's centre ``(x, y, radius)`` in field coordinates."""
        return np.array([self.x, self.y, self.radius])


@dataclass(frozen=True)
class Goal:
    """A goal: two posts joined at the top by a crossbar.

    Two posts of ``post_width`` mm, ``width`` mm apart (centre to centre), joined at
    the top by a crossbar of the same thickness; the top of the bar is ``height`` mm above the
    ground, the height :math:`h_R` of the landmark in (2.28). The goal line through the posts
    runs in direction ``axis`` (rad) through the goal's centre ``(x, y)``. Posts are drawn as
    upright rectangles facing the camera (the image of a cylinder).

    Parameters
    ----------
    x, y : float
        The goal's centre in field coordinates, mm, within ``MAX_FIELD_SIZE`` of the origin.
    width : float
        Distance between the posts' centres, mm, in (0, 1e4].
    height : float
        Height of the top of the crossbar above the ground (:math:`h_R`), mm, in (0, 1e4].
    colour : str, optional
        ``"yellow"`` (default) or ``"blue"``.
    post_width : float, optional
        Thickness of the posts and the crossbar, mm, in (0, 1e3] and smaller than ``width``;
        100 by default.
    axis : float, optional
        Direction of the goal line, rad, in [-pi, pi]; pi/2 by default.

    Raises
    ------
    ValueError
        If a field is out of range or ``post_width >= width``.
    """

    x: float
    y: float
    width: float
    height: float
    colour: str = "yellow"
    post_width: float = 100.0
    axis: float = math.pi / 2

    def __post_init__(self) -> None:
        x, y = _ground_xy("(x, y)", (v.finite_scalar("x", self.x), v.finite_scalar("y", self.y)))
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "y", y)
        object.__setattr__(self, "width", _length("width", self.width, 1e4))
        object.__setattr__(self, "height", _length("height", self.height, 1e4))
        v.choice("colour", self.colour, ("yellow", "blue"))
        object.__setattr__(self, "post_width", _length("post_width", self.post_width, 1e3))
        object.__setattr__(self, "axis", v.in_range("axis", self.axis, -math.pi, math.pi))
        if self.post_width >= self.width:
            raise ValueError(f"post_width must be smaller than width = {self.width!r}, got "
                             f"{self.post_width!r}")

    @property
    def posts(self) -> Array:
        """The two posts' ground positions ``(2, 2)`` (field coordinates)."""
        e = np.array([math.cos(self.axis), math.sin(self.axis)]) * self.width / 2
        c = np.array([self.x, self.y])
        return np.array([c - e, c + e])


@dataclass(frozen=True)
class Robot:
    """Another robot as a simple dark box standing on the ground.

    Footprint ``length`` x ``width`` mm centred at ``(x, y)`` (field coordinates), turned by
    ``heading`` (rad, its length along the heading), ``height`` mm high. Its *foot point* is
    the midpoint of the bottom edge of the side that faces the camera (:class:`RobotTruth`).

    Parameters
    ----------
    x, y : float
        The footprint's centre in field coordinates, mm, within ``MAX_FIELD_SIZE`` of the origin.
    heading : float, optional
        The box's heading, rad, in [-pi, pi]; 0 by default.
    length : float, optional
        Footprint length along the heading, mm, in (0, 1e4]; 300 by default.
    width : float, optional
        Footprint width, mm, in (0, 1e4]; 180 by default.
    height : float, optional
        Box height, mm, in (0, 1e4]; 250 by default.

    Raises
    ------
    ValueError
        If a field is not finite or out of range.
    """

    x: float
    y: float
    heading: float = 0.0
    length: float = 300.0
    width: float = 180.0
    height: float = 250.0

    def __post_init__(self) -> None:
        x, y = _ground_xy("(x, y)", (v.finite_scalar("x", self.x), v.finite_scalar("y", self.y)))
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "y", y)
        object.__setattr__(self, "heading", v.in_range("heading", self.heading, -math.pi, math.pi))
        for name in ("length", "width", "height"):
            object.__setattr__(self, name, _length(name, getattr(self, name), 1e4))

    @property
    def footprint(self) -> Array:
        """The footprint's corners ``(4, 2)``, counter-clockwise (field coordinates)."""
        hl, hw = self.length / 2, self.width / 2
        local = np.array([[hl, hw], [-hl, hw], [-hl, -hw], [hl, -hw]])
        return local @ rot_2d(self.heading).T + np.array([self.x, self.y])


@dataclass(frozen=True)
class Grid:
    """A white calibration grid on the ground (fig. 2.14).

    ``nx`` x ``ny`` square cells of ``cell`` mm (20 cm in the thesis), lines ``line_width`` mm
    wide. Vertex ``(i, j)`` is at ``(x, y) + i cell e1 + j cell e2`` with
    ``e1 = (cos heading, sin heading)`` and ``e2`` its left normal (field coordinates).

    Parameters
    ----------
    x, y : float
        Vertex ``(0, 0)`` in field coordinates, mm, within ``MAX_FIELD_SIZE`` of the origin.
    nx, ny : int, optional
        Number of cells along ``e1`` and ``e2``, in [1, 50]; 3 and 4 by default.
    cell : float, optional
        Cell size, mm, in (0, 1e4]; 200 by default.
    line_width : float, optional
        Width of the lines, mm, in (0, 1e3] and smaller than ``cell``; 30 by default.
    heading : float, optional
        Direction of ``e1``, rad, in [-pi, pi]; 0 by default.

    Raises
    ------
    ValueError
        If a field is out of range or ``line_width >= cell``.
    """

    x: float
    y: float
    nx: int = 3
    ny: int = 4
    cell: float = 200.0
    line_width: float = 30.0
    heading: float = 0.0

    def __post_init__(self) -> None:
        x, y = _ground_xy("(x, y)", (v.finite_scalar("x", self.x), v.finite_scalar("y", self.y)))
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "y", y)
        object.__setattr__(self, "nx", v.integer("nx", self.nx, minimum=1, maximum=50))
        object.__setattr__(self, "ny", v.integer("ny", self.ny, minimum=1, maximum=50))
        object.__setattr__(self, "cell", _length("cell", self.cell, 1e4))
        object.__setattr__(self, "line_width", _length("line_width", self.line_width, 1e3))
        object.__setattr__(self, "heading", v.in_range("heading", self.heading, -math.pi, math.pi))
        if self.line_width >= self.cell:
            raise ValueError(f"line_width must be smaller than cell = {self.cell!r}, got "
                             f"{self.line_width!r}")

    @property
    def vertices(self) -> Array:
        """The vertices ``(nx + 1, ny + 1, 2)``: ``vertices[i, j]`` (field coordinates)."""
        e1 = np.array([math.cos(self.heading), math.sin(self.heading)])
        e2 = np.array([-e1[1], e1[0]])
        i = np.arange(self.nx + 1)[:, None, None]
        j = np.arange(self.ny + 1)[None, :, None]
        return np.array([self.x, self.y]) + self.cell * (i * e1 + j * e2)

    @property
    def strips(self) -> tuple[Strip, ...]:
        """The grid's lines as strips: ``nx + 1`` along ``e2``, then ``ny + 1`` along ``e1``."""
        vx = self.vertices
        out = [Strip(tuple(vx[i, 0]), tuple(vx[i, -1]), self.line_width)
               for i in range(self.nx + 1)]
        out += [Strip(tuple(vx[0, j]), tuple(vx[-1, j]), self.line_width)
                for j in range(self.ny + 1)]
        return tuple(out)


def _items(name: str, value: Any, cls: type) -> tuple:
    items = tuple(v.sequence(name, value, f"a sequence of {cls.__name__}"))
    for i, x in enumerate(items):
        v.instance(f"{name}[{i}]", x, cls)
    return items


@dataclass(frozen=True)
class Scene:
    """What the camera can see, in field coordinates (mm).

    White ``strips`` (field lines), ``balls``, ``goals``, other ``robots``, calibration
    ``grids`` and the ``carpet`` polygon ``(K, 2)`` (None: the floor everywhere). Build one from
    a field with :meth:`from_field`; add objects with ``dataclasses.replace(scene, balls=...)``.

    Parameters
    ----------
    strips : sequence of Strip, optional
        The white lines on the ground; none by default.
    balls : sequence of Ball, optional
        The balls; none by default.
    goals : sequence of Goal, optional
        The goals; none by default.
    robots : sequence of Robot, optional
        Other robots; none by default.
    grids : sequence of Grid, optional
        Calibration grids; none by default.
    carpet : array_like, shape (K, 2), optional
        The carpet's polygon (at least 3 points, within ``MAX_FIELD_SIZE`` of the origin), mm;
        None (the floor everywhere) by default.

    Raises
    ------
    ValueError
        If an item is not of its class, or ``carpet`` is not a finite polygon of at least 3
        points within ``MAX_FIELD_SIZE``.
    """

    strips: tuple[Strip, ...] = ()
    balls: tuple[Ball, ...] = ()
    goals: tuple[Goal, ...] = ()
    robots: tuple[Robot, ...] = ()
    grids: tuple[Grid, ...] = ()
    carpet: tuple[tuple[float, float], ...] | None = None

    def __post_init__(self) -> None:
        for name, cls in (("strips", Strip), ("balls", Ball), ("goals", Goal),
                          ("robots", Robot), ("grids", Grid)):
            object.__setattr__(self, name, _items(name, getattr(self, name), cls))
        if self.carpet is not None:
            c = v.finite_array("carpet", self.carpet, ndim=(2,), last=2)
            if len(c) < 3:
                raise ValueError(f"carpet must be a polygon of at least 3 points, got {len(c)}")
            if np.any(np.abs(c) > MAX_FIELD_SIZE):
                raise ValueError(f"carpet must lie within MAX_FIELD_SIZE = {MAX_FIELD_SIZE:g} mm")
            object.__setattr__(self, "carpet", tuple(map(tuple, c.tolist())))

    def _all_strips(self) -> tuple[tuple[Strip, ...], tuple[Array, ...]]:
        """The strips with the grids' lines, and their corners (computed once per scene)."""
        cached = self.__dict__.get("_strips_cache")
        if cached is None:
            strips = tuple(self.strips) + tuple(st for g in self.grids for st in g.strips)
            cached = (strips, tuple(_corners(strips)))
            object.__setattr__(self, "_strips_cache", cached)
        return cached

    @classmethod
    def from_field(cls, field: Field, *, goal_height: float | None = None,
                   post_width: float = 100.0) -> "Scene":
        """A scene of a field: its lines, its carpet and two goals.

        The field's lines (:attr:`Field.lines <worldmodel.core.field.Field.lines>`, as strips of
        its line width), its carpet, and a blue goal at ``x = -length/2`` and a yellow one at
        ``x = +length/2`` of the field's goal width (the field module's convention: x points
        to the yellow goal). ``goal_height`` (mm) defaults to the height of the field's post
        landmarks; a field without posts (the four-legged field) needs it.

        Parameters
        ----------
        field : Field
            The field.
        goal_height : float, optional
            Height of the goals (top of the crossbar), mm, in (0, 1e4]; the height of the field's
            post landmarks by default.
        post_width : float, optional
            Thickness of the goal posts, mm, in (0, 1e3]; 100 by default.

        Returns
        -------
        Scene
            The field's strips, the two goals and the carpet rectangle.

        Raises
        ------
        ValueError
            If ``field`` is not a :class:`~worldmodel.core.field.Field`, ``goal_height`` is missing
            for a field without post landmarks, or an argument is out of range.
        """
        v.instance("field", field, Field)
        if goal_height is None:
            posts = [lm for lm in field.landmarks if lm.kind == "post"]
            if not posts:
                raise ValueError(f"goal_height must be given for {field.name}: it has no post "
                                 "landmarks")
            goal_height = posts[0].height
        gh = _length("goal_height", goal_height, 1e4)
        pw = _length("post_width", post_width, 1e3)
        strips = tuple(Strip(tuple(ln.endpoints[0]), tuple(ln.endpoints[1]), field.line_width)
                       for ln in field.lines)
        hx = field.length / 2
        goals = (Goal(-hx, 0.0, field.goal_width, gh, "blue", pw),
                 Goal(hx, 0.0, field.goal_width, gh, "yellow", pw))
        cx, cy = field.carpet_length / 2, field.carpet_width / 2
        return cls(strips=strips, goals=goals, carpet=((-cx, -cy), (cx, -cy), (cx, cy), (-cx, cy)))


# =========================================================================== ground truth


@dataclass(frozen=True)
class PointTruth:
    """A ground point of the scene.

    ``ground`` ``(x, y)`` in the robot frame (mm), its pixel (None if it is not in front of the
    camera) and whether that pixel lies in the image.

    Parameters
    ----------
    ground : tuple of float
        The point ``(x, y)`` on the ground in the robot frame, mm.
    pixel : tuple of float or None
        Its pixel ``(u, v)``, or None if it is not in front of the camera.
    in_image : bool
        Whether the pixel lies in the image.
    """

    ground: tuple[float, float]
    pixel: tuple[float, float] | None
    in_image: bool


@dataclass(frozen=True)
class BallTruth:
    """The ball as drawn.

    ``centre``: the pixel of the sphere's centre (its projection); ``ellipse_centre``, ``axes``
    ``(a, b)`` (semi-axes, px, ``a >= b``) and ``angle`` (rad, of the major axis from the u
    axis) describe the silhouette; ``radius = sqrt(a b)`` (px). ``alpha`` (angular radius,
    (2.17)) and ``gamma`` (elevation of the centre above the optical axis) are what
    :func:`worldmodel.vision.reference.ball_observation` gives. ``distance`` is the ground
    distance from the robot's origin to the ball (mm). ``in_image``: the whole silhouette is an
    ellipse inside the image.

    Parameters
    ----------
    centre : tuple of float or None
        Pixel of the sphere's centre, or None if it is not in front of the camera.
    ellipse_centre : tuple of float or None
        Centre of the elliptic silhouette, px; None if the silhouette is no ellipse.
    axes : tuple of float or None
        Semi-axes ``(a, b)`` of the silhouette, px, ``a >= b``; None if no ellipse.
    angle : float or None
        Angle of the major axis from the u axis, rad; None if no ellipse.
    radius : float or None
        ``sqrt(a b)``, px; None if no ellipse.
    alpha : float
        Angular radius (2.17), rad (pi/2 with the camera inside the ball).
    gamma : float or None
        Elevation of the centre above the optical axis, rad; None if the centre is behind
        the camera.
    distance : float
        Ground distance from the robot's origin to the ball, mm.
    in_image : bool
        Whether the whole silhouette is an ellipse inside the image.
    """

    centre: tuple[float, float] | None
    ellipse_centre: tuple[float, float] | None
    axes: tuple[float, float] | None
    angle: float | None
    radius: float | None
    alpha: float
    gamma: float | None
    distance: float
    in_image: bool


@dataclass(frozen=True)
class PostTruth:
    """A goal post.

    ``colour``, its ``ground`` position (robot frame), the pixels of its ``top`` (the top of
    the crossbar above the post's axis, height :math:`h_R`) and of its ``foot`` (None if not in
    front of the camera), and whether both lie in the image.

    Parameters
    ----------
    colour : str
        ``"yellow"`` or ``"blue"``.
    ground : tuple of float
        The post's position ``(x, y)`` on the ground, robot frame, mm.
    top : tuple of float or None
        Pixel of the post's top (height :math:`h_R`), or None if not in front of the camera.
    foot : tuple of float or None
        Pixel of the post's foot, or None if not in front of the camera.
    in_image : bool
        Whether both top and foot lie in the image.
    """

    colour: str
    ground: tuple[float, float]
    top: tuple[float, float] | None
    foot: tuple[float, float] | None
    in_image: bool


@dataclass(frozen=True)
class RobotTruth:
    """Another robot, as seen.

    Its ``foot`` point (robot frame, the midpoint of the bottom edge of its side that faces the
    camera), that point's ``pixel`` (or None), the ground ``distance`` from the robot's origin
    to it (mm), and whether the pixel is in the image.

    Parameters
    ----------
    foot : tuple of float
        The foot point ``(x, y)``, robot frame, mm.
    pixel : tuple of float or None
        Its pixel ``(u, v)``, or None if not in front of the camera.
    distance : float
        Ground distance from the robot's origin to the foot point, mm.
    in_image : bool
        Whether the pixel is in the image.
    """

    foot: tuple[float, float]
    pixel: tuple[float, float] | None
    distance: float
    in_image: bool


@dataclass(frozen=True)
class LineTruth:
    """A strip's centreline: its ends on the ground (robot frame) and its image line.

    The image line ``(a, b, c)`` with ``a u + b v + c = 0`` and ``a^2 + b^2 = 1`` (None if no
    part of the centreline lies in front of the camera).

    Parameters
    ----------
    start, end : tuple of float
        The centreline's ends ``(x, y)``, robot frame, mm.
    line : tuple of float or None
        The image line ``(a, b, c)``, normalized, or None.
    """

    start: tuple[float, float]
    end: tuple[float, float]
    line: tuple[float, float, float] | None


@dataclass(frozen=True)
class Truth:
    """The ground truth of a rendered image (robot frame, pixels).

    The true camera's ``horizon`` line ``(a, b, c)`` (:meth:`Camera.horizon_line`, None if it
    has none), the ``balls``, goal ``posts``, other ``robots``, the strips' centre ``lines``,
    the ``corners`` (points where two strips' centrelines meet at an end, at an angle of more
    than 30°) and each grid's ``grid_vertices`` (a tuple per grid of ``(nx + 1) * (ny + 1)``
    points, vertex ``(i, j)`` at index ``i * (ny + 1) + j``).

    Parameters
    ----------
    horizon : tuple of float or None
        The horizon line ``(a, b, c)`` in the image, or None.
    balls : tuple of BallTruth
        One per ball of the scene.
    posts : tuple of PostTruth
        Two per goal of the scene.
    robots : tuple of RobotTruth
        One per other robot of the scene.
    lines : tuple of LineTruth
        One per strip (the grids' lines included).
    corners : tuple of PointTruth
        The corners of the strips.
    grid_vertices : tuple of tuple of PointTruth
        Per grid, its vertices.
    """

    horizon: tuple[float, float, float] | None
    balls: tuple[BallTruth, ...]
    posts: tuple[PostTruth, ...]
    robots: tuple[RobotTruth, ...]
    lines: tuple[LineTruth, ...]
    corners: tuple[PointTruth, ...]
    grid_vertices: tuple[tuple[PointTruth, ...], ...]


@dataclass(frozen=True)
class Rendering:
    """What :func:`render` returns.

    The RGB ``image`` ``(height, width, 3)`` (uint8), the :class:`Truth`, the ``camera`` it was
    drawn with and the robot's ``pose`` on the field.

    Parameters
    ----------
    image : numpy.ndarray of uint8, shape (height, width, 3)
        The RGB image.
    truth : Truth
        Its ground truth.
    camera : Camera
        The camera (true pose) it was drawn with.
    pose : Pose2D
        The robot's pose on the field.
    """

    image: NDArray[np.uint8] = field(repr=False)
    truth: Truth
    camera: Camera
    pose: Pose2D


# =========================================================================== geometry


def ground_to_robot(pose: Pose2D, points: ArrayLike) -> Array:
    r"""Field coordinates ``(..., 2)`` -> the robot frame of a robot at ``pose``.

    The inverse of (A.3), :math:`R(-\alpha)(p - t)`.

    Parameters
    ----------
    pose : Pose2D
        The robot's pose on the field (translation :math:`t`, mm; heading :math:`\alpha`, rad).
    points : array_like, shape (2,), (N, 2) or (M, N, 2)
        Points in field coordinates, mm, finite.

    Returns
    -------
    numpy.ndarray
        The points in the robot frame, mm, of the shape of ``points``.

    Raises
    ------
    ValueError
        If ``pose`` is not a :class:`~worldmodel.core.geometry.Pose2D`, ``points`` is not a
        finite array of that shape, or the result overflows.
    """
    v.instance("pose", pose, Pose2D)
    p = v.finite_array("points", points, ndim=(1, 2, 3), last=2)
    with np.errstate(over="ignore", invalid="ignore"):
        out = (p - pose.translation) @ rot_2d(pose.alpha)
    return v.finite_result(out, "the robot-frame points", points=p, pose=pose)


def _g2r(pose: Pose2D, points: Array) -> Array:
    """:func:`ground_to_robot` without the checks (internal, validated input)."""
    return (np.asarray(points, float) - pose.translation) @ rot_2d(pose.alpha)


def _to_cam(cam: Camera, p: Array) -> Array:
    """:meth:`Camera.to_camera` without the checks (internal)."""
    return (p - cam.pose.omega) @ cam._r


def _clip_near(poly: Array, near: float) -> Array:
    """Sutherland-Hodgman: the part of a camera-frame polygon ``(K, 3)`` with ``x >= near``."""
    out = []
    n = len(poly)
    for k in range(n):
        a, b = poly[k], poly[(k + 1) % n]
        ina, inb = a[0] >= near, b[0] >= near
        if ina:
            out.append(a)
        if ina != inb:
            t = (near - a[0]) / (b[0] - a[0])
            out.append(a + t * (b - a))
    return np.array(out) if out else np.empty((0, 3))


def _clip_halfplane(poly: Array, a: float, b: float, c: float) -> Array:
    """The part of a 2D polygon with ``a u + b v + c <= 0``."""
    out = []
    n = len(poly)
    if n == 0:
        return poly
    s = poly @ np.array([a, b]) + c
    for k in range(n):
        p, q = poly[k], poly[(k + 1) % n]
        sp, sq = s[k], s[(k + 1) % n]
        if sp <= 0:
            out.append(p)
        if (sp <= 0) != (sq <= 0):
            out.append(p + sp / (sp - sq) * (q - p))
    return np.array(out) if out else np.empty((0, 2))


def _clip_rect(poly: Array, lo: tuple[float, float], hi: tuple[float, float]) -> Array:
    for a, b, c in ((-1.0, 0.0, lo[0]), (1.0, 0.0, -hi[0]), (0.0, -1.0, lo[1]),
                    (0.0, 1.0, -hi[1])):
        poly = _clip_halfplane(poly, a, b, c)
        if len(poly) == 0:
            break
    return poly


def _project_camera(cam: Camera, pc: Array) -> Array:
    k = cam.intrinsics
    return np.stack([k.cx - k.fx * pc[..., 1] / pc[..., 0],
                     k.cy - k.fy * pc[..., 2] / pc[..., 0]], axis=-1)


def _shrink(poly: Array, d: float) -> Array:
    """A convex polygon moved inward by ``d`` (canvas px) along every edge's normal.

    ``cv2.fillPoly`` fills every pixel whose centre lies in the polygon *grown* by half a
    pixel (its vertices rounded, both ends of a span included): a strip ``w`` pixels wide
    covers ``w + 1``. Shrinking by half a pixel first makes the filled area right on average
    (the rest is the rounding of the edges to canvas pixels: at most half a canvas pixel).
    Polygons too thin to shrink are drawn as they are."""
    nxt = np.concatenate([poly[1:], poly[:1]])
    e = nxt - poly
    keep = np.hypot(e[:, 0], e[:, 1]) > 1e-6
    p = poly[keep] if not keep.all() else poly
    if len(p) < 3:
        return poly
    nxt = np.concatenate([p[1:], p[:1]])
    e = nxt - p
    area = float(np.sum(p[:, 0] * nxt[:, 1] - nxt[:, 0] * p[:, 1]))
    if abs(area) < 1e-9:
        return poly
    n = np.stack([e[:, 1], -e[:, 0]], axis=1) / np.hypot(e[:, 0], e[:, 1])[:, None]
    if area > 0:                                 # inward normals for either orientation
        n = -n
    off = np.sum(n * p, axis=1) + d              # offset lines n . x = off
    n0 = np.concatenate([n[-1:], n[:-1]])
    o0 = np.concatenate([off[-1:], off[:-1]])
    det = n0[:, 0] * n[:, 1] - n0[:, 1] * n[:, 0]
    if np.any(np.abs(det) < 1e-12):
        return poly
    out = np.stack([(o0 * n[:, 1] - off * n0[:, 1]) / det,
                    (n0[:, 0] * off - n[:, 0] * o0) / det], axis=1)
    e2 = np.concatenate([out[1:], out[:1]]) - out
    if np.any(np.sum(e2 * e, axis=1) <= 0):      # an edge turned round: too thin
        return poly
    return out


class _Canvas:
    """The supersampled canvas and the pixel -> canvas mapping ``X = u s - 1/2``."""

    SHIFT = 4

    def __init__(self, cam: Camera, s: int, colour: tuple[int, int, int]):
        k = cam.intrinsics
        self.cam, self.s = cam, s
        self.omega, self.rot = cam.pose.omega, cam.rotation
        self.w, self.h = k.width, k.height
        row = np.array(colour, np.uint8)[None, None, :]
        self.img = np.repeat(np.repeat(row, k.width * s, axis=1), k.height * s, axis=0)
        m = 2.0 * max(self.w, self.h)
        self.lo, self.hi = (-m, -m), (self.w + m, self.h + m)

    def fill_pixels(self, poly: Array, colour: tuple[int, int, int]) -> None:
        """Fill a polygon given in camera pixels ``(K, 2)``."""
        if len(poly) == 0:
            return
        lo, hi = poly.min(axis=0), poly.max(axis=0)
        if hi[0] < 0 or hi[1] < 0 or lo[0] > self.w or lo[1] > self.h:
            return                                # entirely outside the image
        if lo[0] < self.lo[0] or lo[1] < self.lo[1] or hi[0] > self.hi[0] or hi[1] > self.hi[1]:
            poly = _clip_rect(poly, self.lo, self.hi)
        if len(poly) < 3:
            return
        pts = np.round(_shrink((poly * self.s - 0.5), 0.5) * (1 << self.SHIFT)).astype(np.int32)
        _cv2().fillPoly(self.img, [pts], colour, lineType=8, shift=self.SHIFT)

    def fill_robot(self, poly_robot: Array, colour: tuple[int, int, int]) -> None:
        """Fill a polygon given in robot coordinates ``(K, 3)``: near-plane clip, project."""
        pc = _clip_near((poly_robot - self.omega) @ self.rot, NEAR_PLANE)
        if len(pc) >= 3:
            self.fill_pixels(_project_camera(self.cam, pc), colour)


def _ball_conic(cam: Camera, centre_c: Array, r: float) -> Array:
    r"""The silhouette of a sphere as a conic in pixels: ``(u, v, 1) M (u, v, 1)^T > 0`` inside.

    A viewing direction :math:`d` lies inside the tangent cone iff
    :math:`(d\cdot C)^2 > |d|^2 (|C|^2 - r^2)` (its angle to the centre direction is below the
    angular radius, :math:`\sin\alpha = r/|C|`, (2.17)); with ``d = A (u, v, 1)`` of (2.10)."""
    k = cam.intrinsics
    a = np.array([[0.0, 0.0, 1.0], [-1.0 / k.fx, 0.0, k.cx / k.fx], [0.0, -1.0 / k.fy, k.cy / k.fy]])
    q = np.outer(centre_c, centre_c) - (centre_c @ centre_c - r * r) * np.eye(3)
    return a.T @ q @ a


def _conic_ellipse(m: Array) -> tuple[Array, Array, Array] | None:
    """Centre, semi-axes ``(a, b)`` (a >= b) and axis directions (columns) of the ellipse
    ``{p : (p, 1) M (p, 1)^T > 0}``, or None if the conic is no (real) ellipse."""
    m2, mv, m0 = m[:2, :2], m[:2, 2], m[2, 2]
    try:
        c = -np.linalg.solve(m2, mv)
    except np.linalg.LinAlgError:
        return None
    kk = m0 + mv @ c
    if not kk > 0:
        return None
    lam, vec = np.linalg.eigh(-m2 / kk)
    if not np.all(lam > 0):
        return None
    axes = 1.0 / np.sqrt(lam)               # ascending lam -> descending axes
    return c, axes, vec


def _box_faces(rb: Robot, pose: Pose2D) -> list[tuple[Array, Array, str]]:
    """(polygon (4, 3) robot frame, outward normal, colour key) of the box's top and sides."""
    fp = _g2r(pose, rb.footprint)
    lo = np.column_stack([fp, np.zeros(4)])
    hi = np.column_stack([fp, np.full(4, rb.height)])
    faces = [(hi[::-1].copy(), np.array([0.0, 0.0, 1.0]), "robot top")]
    centre = fp.mean(axis=0)
    for k in range(4):
        a, b = k, (k + 1) % 4
        poly = np.array([lo[a], lo[b], hi[b], hi[a]])
        mid = (fp[a] + fp[b]) / 2 - centre
        n = np.array([mid[0], mid[1], 0.0]) / np.linalg.norm(mid)
        faces.append((poly, n, "robot front" if k % 2 == 1 else "robot side"))
    return faces


def _robot_foot(rb: Robot, pose: Pose2D) -> Array:
    """The midpoint of the footprint edge facing the robot's origin (robot frame)."""
    fp = _g2r(pose, rb.footprint)
    centre = fp.mean(axis=0)
    best, best_d = None, -math.inf
    for k in range(4):
        a, b = fp[k], fp[(k + 1) % 4]
        mid = (a + b) / 2
        n = (mid - centre) / np.linalg.norm(mid - centre)
        facing = float(n @ (-mid) / (np.linalg.norm(mid) + 1e-12))   # towards the origin
        if facing > best_d:
            best, best_d = mid, facing
    return best


def _pixel_or_none(cam: Camera, p: Array) -> tuple[float, float] | None:
    pc = _to_cam(cam, p)
    if pc[0] <= NEAR_PLANE:
        return None
    u, w = _project_camera(cam, pc)
    return (float(u), float(w))


def _inside(cam: Camera, px: tuple[float, float] | None) -> bool:
    k = cam.intrinsics
    return px is not None and 0.0 <= px[0] <= k.width and 0.0 <= px[1] <= k.height


def _image_line(cam: Camera, a: Array, b: Array) -> tuple[float, float, float] | None:
    """The image line of the ground segment a-b (robot frame, z = 0), clipped at the near plane."""
    seg = _clip_near(_to_cam(cam, np.array([[*a, 0.0], [*b, 0.0], [*b, 0.0]])), NEAR_PLANE)
    if len(seg) < 2:
        return None
    px = _project_camera(cam, seg)
    d = px[1:] - px[0]
    k = int(np.argmax(np.linalg.norm(d, axis=1)))
    if np.linalg.norm(d[k]) < 1e-9:
        return None
    p, q = px[0], px[k + 1]
    n = np.array([q[1] - p[1], p[0] - q[0]])
    n /= np.linalg.norm(n)
    return (float(n[0]), float(n[1]), float(-n @ p))


def _corners(strips: tuple[Strip, ...]) -> list[Array]:
    """Points where two strips' centrelines meet at an end point, at an angle > 30 degrees."""
    ends = []
    for s in strips:
        a, b = np.array(s.start), np.array(s.end)
        e = (b - a) / np.linalg.norm(b - a)
        ends += [(a, e), (b, -e)]
    out: list[Array] = []
    for i in range(len(ends)):
        for j in range(i + 1, len(ends)):
            if i // 2 == j // 2:
                continue
            (p, e), (q, f) = ends[i], ends[j]
            if np.linalg.norm(p - q) < 1e-6 and abs(float(e @ f)) < math.cos(math.radians(30)):
                if not any(np.linalg.norm(p - o) < 1e-6 for o in out):
                    out.append(p)
    return out


# =========================================================================== rendering


def _motion_kernel(length: float, angle: float) -> Array:
    """A line kernel: a box of ``length`` px in the image direction ``angle``, each sample
    splatted bilinearly (so, along the line, a box convolved with a 1 px tent: variance
    ``length**2 / 12 + 1/6``)."""
    n = int(math.ceil(length)) | 1
    n = max(n, 3)
    ker = np.zeros((n, n), np.float32)
    c = (n - 1) / 2
    m = max(int(8 * length), 2)
    t = ((np.arange(m) + 0.5) / m - 0.5) * length    # a box of the length, sampled evenly
    xs = c + t * math.cos(angle)
    ys = c + t * math.sin(angle)
    for x, y in zip(xs, ys):                     # bilinear splat of the blur path
        x0, y0 = int(math.floor(x)), int(math.floor(y))
        fx, fy = x - x0, y - y0
        for dx, dy, w in ((0, 0, (1 - fx) * (1 - fy)), (1, 0, fx * (1 - fy)),
                          (0, 1, (1 - fx) * fy), (1, 1, fx * fy)):
            if 0 <= y0 + dy < n and 0 <= x0 + dx < n:
                ker[y0 + dy, x0 + dx] += w
    return ker / ker.sum()


def render(camera: Camera, scene: Scene, *, rng: np.random.Generator, pose: Pose2D | None = None,
           noise: float = 4.0, blur: float = 0.0, blur_angle: float = math.pi / 2,
           supersample: int = 3) -> Rendering:
    """Draw what ``camera`` (its true pose, in the robot frame) sees of ``scene`` (module docs).

    Parameters
    ----------
    camera : Camera
        The camera with its *true* pose: intrinsics from :mod:`worldmodel.vision.robots` (the
        robot's resolution and opening angles), pose in the robot frame.
    scene : Scene
        The scene in field coordinates.
    rng : numpy.random.Generator
        The random generator of the sensor noise.
    pose : Pose2D, optional
        The robot's pose on the field (the origin of its frame), within ``MAX_FIELD_SIZE`` of
        the origin; default the field's origin, heading 0 (robot frame = field frame).
    noise : float, optional
        Standard deviation of the Gaussian sensor noise, grey levels of 255, in [0, 100]
        (4 by default).
    blur : float, optional
        Length of the motion blur, pixels, in [0, 50] (0: none, the default); a line kernel of
        that length in the image direction ``blur_angle``.
    blur_angle : float, optional
        Direction of the motion blur in the image, rad, in [-pi, pi] (pi/2, the default:
        vertical, as from a tilt sway).
    supersample : int, optional
        Drawing resolution relative to the camera's, 1-8 (3 by default): the anti-aliasing;
        the canvas must stay within ``MAX_CANVAS_PIXELS``.

    Returns
    -------
    Rendering
        The uint8 RGB image, its :class:`Truth`, the camera and the pose.

    Raises
    ------
    ValueError
        If an argument is of the wrong type or out of range (named in the message), or the
        canvas would exceed ``MAX_CANVAS_PIXELS``.
    ImportError
        If OpenCV is not installed.
    """
    cam = v.instance("camera", camera, Camera, "a worldmodel Camera")
    sc = v.instance("scene", scene, Scene)
    rng = v.generator("rng", rng)
    ps = Pose2D(0.0, 0.0, 0.0) if pose is None else v.instance("pose", pose, Pose2D)
    sigma = v.in_range("noise", noise, 0.0, 100.0)
    bl = v.in_range("blur", blur, 0.0, 50.0)
    ba = v.in_range("blur_angle", blur_angle, -math.pi, math.pi)
    s = v.integer("supersample", supersample, minimum=1, maximum=8)
    k = cam.intrinsics
    if k.width * k.height * s * s > MAX_CANVAS_PIXELS:
        raise ValueError(f"camera ({k.width} x {k.height} px) times supersample**2 = {s * s} "
                         f"exceeds MAX_CANVAS_PIXELS = {MAX_CANVAS_PIXELS}")
    if abs(ps.x) > MAX_FIELD_SIZE or abs(ps.y) > MAX_FIELD_SIZE:
        raise ValueError(f"pose must lie within MAX_FIELD_SIZE = {MAX_FIELD_SIZE:g} mm, got {ps!r}")
    cv2 = _cv2()

    canvas = _Canvas(cam, s, COLOURS["wall"])
    # the ground: below the horizon line (where pixel rays meet z = 0), floor then carpet
    rect = np.array([[0.0, 0.0], [k.width, 0.0], [k.width, k.height], [0.0, k.height]])
    try:
        hz = cam.horizon_line()
        horizon: tuple[float, float, float] | None = tuple(float(x) for x in hz)
        floor = _clip_halfplane(rect, *hz)
    except ValueError:                           # image plane parallel to the ground
        horizon = None
        below = cam.is_below_horizon(np.array([k.cx, k.cy]))
        floor = rect if bool(below) else np.empty((0, 2))
    if len(floor) >= 3:
        canvas.fill_pixels(floor, COLOURS["floor"])

    def ground_poly(xy_field: Array) -> Array:
        xy = _g2r(ps, xy_field)
        return np.column_stack([xy, np.zeros(len(xy))])

    if sc.carpet is not None:
        canvas.fill_robot(ground_poly(np.array(sc.carpet)), COLOURS["carpet"])
    strips, corners = sc._all_strips()
    for st in strips:
        canvas.fill_robot(ground_poly(st.corners), COLOURS["white"])

    # upright objects, far to near
    omega = cam.pose.omega
    items: list[tuple[float, str, Any]] = []
    for g in sc.goals:
        c = _g2r(ps, np.array([g.x, g.y]))
        items.append((float(np.hypot(*(c - omega[:2]))), "goal", g))
    for rb in sc.robots:
        c = _g2r(ps, np.array([rb.x, rb.y]))
        items.append((float(np.hypot(*(c - omega[:2]))), "robot", rb))
    for b in sc.balls:
        c = _g2r(ps, np.array([b.x, b.y]))
        items.append((float(np.hypot(*(c - omega[:2]))), "ball", b))
    items.sort(key=lambda it: -it[0])
    for _, kind, obj in items:
        if kind == "goal":
            _draw_goal(canvas, obj, ps)
        elif kind == "robot":
            for poly, n, col in _box_faces(obj, ps):
                if float(n @ (omega - poly.mean(axis=0))) > 0:
                    canvas.fill_robot(poly, COLOURS[col])
        else:
            _draw_ball(canvas, obj, ps)

    img = cv2.resize(canvas.img, (k.width, k.height), interpolation=cv2.INTER_AREA) \
        if s > 1 else canvas.img
    if bl > 0 or sigma > 0:
        out = img.astype(np.float32)
        if bl > 0:
            out = cv2.filter2D(out, -1, _motion_kernel(bl, ba), borderType=cv2.BORDER_REFLECT)
        if sigma > 0:
            noise_img = rng.standard_normal(out.shape, dtype=np.float32)
            noise_img *= sigma
            out += noise_img
        out += 0.5                               # round half up on the clipped values
        np.clip(out, 0.0, 255.0, out=out)
        image = out.astype(np.uint8)
    else:
        image = img
    truth = _truth(cam, sc, ps, horizon, strips, corners)
    return Rendering(image=image, truth=truth, camera=cam, pose=ps)


def _draw_goal(canvas: _Canvas, g: Goal, pose: Pose2D) -> None:
    cam = canvas.cam
    posts = _g2r(pose, g.posts)
    omega = cam.pose.omega
    hw = g.post_width / 2
    for p in posts:                               # billboards facing the optical centre
        d = p - omega[:2]
        n = np.array([-d[1], d[0]]) / max(np.linalg.norm(d), 1e-9)
        a, b = p - hw * n, p + hw * n
        canvas.fill_robot(np.array([[*a, 0.0], [*b, 0.0], [*b, g.height], [*a, g.height]]),
                          COLOURS[g.colour])
    e = (posts[1] - posts[0]) / np.linalg.norm(posts[1] - posts[0])
    a, b = posts[0] - hw * e, posts[1] + hw * e
    z0, z1 = g.height - g.post_width, g.height
    canvas.fill_robot(np.array([[*a, z0], [*b, z0], [*b, z1], [*a, z1]]), COLOURS[g.colour])


def _draw_ball(canvas: _Canvas, b: Ball, pose: Pose2D) -> None:
    cam = canvas.cam
    c = _g2r(pose, np.array([b.x, b.y]))
    cc = _to_cam(cam, np.array([c[0], c[1], b.radius]))
    r = b.radius
    dist = float(np.linalg.norm(cc))
    colour = COLOURS["orange"]
    if dist <= r:                                # the camera inside the ball
        canvas.img[:] = colour
        return
    if cc[0] <= -r:                              # entirely behind the camera
        return
    m = _ball_conic(cam, cc, r)
    off = math.acos(max(-1.0, min(1.0, cc[0] / dist)))
    ell = _conic_ellipse(m) if off + math.asin(r / dist) < math.pi / 2 - 1e-3 else None
    if ell is not None:
        centre, axes, vec = ell
        t = np.linspace(0.0, 2 * math.pi, 256, endpoint=False)
        pts = centre + (np.column_stack([np.cos(t), np.sin(t)]) * axes) @ vec.T
        canvas.fill_pixels(pts, colour)
        return
    # the silhouette reaches infinity (a parabola or hyperbola): test every canvas pixel
    s = canvas.s
    hh, ww = canvas.img.shape[:2]
    uu = (np.arange(ww) + 0.5) / s
    vv = (np.arange(hh) + 0.5) / s
    U, V = np.meshgrid(uu, vv)
    P = np.stack([U, V, np.ones_like(U)], axis=-1)
    k = cam.intrinsics
    d = np.stack([np.ones_like(U), (k.cx - U) / k.fx, (k.cy - V) / k.fy], axis=-1)
    inside = (np.einsum("...i,ij,...j->...", P, m, P) > 0) & (d @ cc > 0)
    canvas.img[inside] = colour


def _truth(cam: Camera, sc: Scene, ps: Pose2D, horizon, strips: tuple[Strip, ...],
           corner_points: tuple[Array, ...]) -> Truth:
    k = cam.intrinsics
    balls = []
    for b in sc.balls:
        c = _g2r(ps, np.array([b.x, b.y]))
        cr = np.array([c[0], c[1], b.radius])
        cc = _to_cam(cam, cr)
        dist = float(np.linalg.norm(cc))
        alpha = math.asin(min(1.0, b.radius / dist)) if dist > b.radius else math.pi / 2
        ell = None
        if cc[0] > 0 and dist > b.radius:
            off = math.acos(max(-1.0, min(1.0, cc[0] / dist)))
            if off + alpha < math.pi / 2 - 1e-3:
                ell = _conic_ellipse(_ball_conic(cam, cc, b.radius))
        centre = _pixel_or_none(cam, cr)
        if ell is not None:
            ec, axes, vec = ell
            ang = math.atan2(vec[1, 0], vec[0, 0])
            t = np.linspace(0.0, 2 * math.pi, 64, endpoint=False)
            pts = ec + (np.column_stack([np.cos(t), np.sin(t)]) * axes) @ vec.T
            inside = bool(np.all((pts >= 0) & (pts <= [k.width, k.height])))
            balls.append(BallTruth(centre, (float(ec[0]), float(ec[1])),
                                   (float(axes[0]), float(axes[1])), ang,
                                   float(math.sqrt(axes[0] * axes[1])), alpha,
                                   math.atan2(cc[2], cc[0]), float(np.hypot(*c)), inside))
        else:
            balls.append(BallTruth(centre, None, None, None, None, alpha,
                                   math.atan2(cc[2], cc[0]) if cc[0] > 0 else None,
                                   float(np.hypot(*c)), False))
    posts = []
    for g in sc.goals:
        for p in _g2r(ps, g.posts):
            top = _pixel_or_none(cam, np.array([p[0], p[1], g.height]))
            foot = _pixel_or_none(cam, np.array([p[0], p[1], 0.0]))
            posts.append(PostTruth(g.colour, (float(p[0]), float(p[1])), top, foot,
                                   _inside(cam, top) and _inside(cam, foot)))
    robots = []
    for rb in sc.robots:
        f = _robot_foot(rb, ps)
        px = _pixel_or_none(cam, np.array([f[0], f[1], 0.0]))
        robots.append(RobotTruth((float(f[0]), float(f[1])), px, float(np.hypot(*f)),
                                 _inside(cam, px)))
    lines = []
    for st in strips:
        a, b = _g2r(ps, np.array([st.start, st.end]))
        lines.append(LineTruth((float(a[0]), float(a[1])), (float(b[0]), float(b[1])),
                               _image_line(cam, a, b)))

    def point(xy_field: Array) -> PointTruth:
        g = _g2r(ps, xy_field)
        px = _pixel_or_none(cam, np.array([g[0], g[1], 0.0]))
        return PointTruth((float(g[0]), float(g[1])), px, _inside(cam, px))

    corners = tuple(point(p) for p in corner_points)
    grid_vertices = tuple(tuple(point(p) for p in g.vertices.reshape(-1, 2)) for g in sc.grids)
    return Truth(horizon, tuple(balls), tuple(posts), tuple(robots), tuple(lines), corners,
                 grid_vertices)
