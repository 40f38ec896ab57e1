r"""Seeing the reference objects of §2.2 in a camera image, with OpenCV -- not from ground truth.

The experiments of thesis §2.4 measure the reference objects in the robot's images. These
detectors do that for the images of :mod:`worldmodel.vision.render` (and would for any RGB
image of a similarly coloured scene); they read only the pixels:

* :func:`detect_ball` -- colour segmentation (HSV) -> the largest orange connected component ->
  its contour refined to sub-pixel edge points (the 50 % crossing of an orange-minus-blue
  profile along rays from the blob's centre) -> an ellipse fit (``cv2.fitEllipse``) -> centre
  and radius in pixels. :func:`~worldmodel.vision.measurements.ball_measurement` inverts the
  projection of a sphere (the silhouette of a ball off the optical axis is an ellipse, elongated
  along the line to the principal point) into the angular radius :math:`\alpha` of (2.17) and
  the centre's elevation :math:`\gamma` of (2.18) (in :mod:`worldmodel.vision.measurements`);
* :func:`detect_lines` -- white segmentation -> edge segments (OpenCV's line segment
  detector, LSD, on the whiteness of the pixels) -> two facing edges paired into a strip ->
  collinear strips merged into lines -> each line fitted by weighted total least squares to
  the white pixels of its band, a thick strip's centreline from its two edges -> centreline,
  extent and thickness; :func:`detect_corners` intersects them (corners of field lines,
  §2.2.2), :func:`detect_grid` orders them into the calibration grid of fig. 2.14;
* :func:`detect_posts` -- yellow or blue segmentation -> the posts of a goal (the columns of
  the goal's blob that reach below its crossbar) -> each post's axis -> the sub-pixel top and
  foot along it (§2.2.3); :func:`~worldmodel.vision.measurements.horizon_from_posts` marks the
  horizon on two posts by the intercept theorem (2.28) and reads off tilt and roll (§2.2.4);
* :func:`detect_robot` -- dark segmentation -> the other robot's blob -> its foot point, the
  middle of the lowest edge of the blob, refined to sub-pixel;
* :func:`ground_image` -- the image projected onto the ground with a camera matrix, the
  picture by which §2.4.1 judges a matrix.

**Not seen.** Every detector raises :class:`~worldmodel.core.exceptions.NotDetectedError` when the
object is not in the image (or too small to be measured); none returns None. Bad *input* (not
an RGB uint8 image) is a plain :class:`ValueError` naming the argument.

Pixels are in the camera module's convention (:mod:`worldmodel.vision.render`): ``(u, v)``, the
pixel in row ``i``, column ``j`` has its centre at ``(j + 0.5, i + 0.5)``. The error bounds of each
detector against the renderer's ground truth are stated and checked in the tests
(``tests/unit/test_perception.py``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from worldmodel.core import validation as v
from worldmodel.core.sequences import longest_true_run, true_runs
from worldmodel.core.exceptions import NotDetectedError
from worldmodel.vision.camera import Camera
from worldmodel.vision.opencv import cv2_module as _cv2

__all__ = [
    "COLOUR_CLASSES", "colour_mask", "BallDetection", "detect_ball", "DetectedLine",
    "detect_lines", "DetectedCorner", "detect_corners", "GridDetection", "detect_grid",
    "PostDetection", "detect_posts", "RobotDetection", "detect_robot", "ground_image",
    "MAX_LINE_WIDTH",
]

Array = NDArray[np.float64]

#: The widest line :func:`detect_lines` looks for by default, px (its ``max_width``): a 5 cm
#: line half a metre before a Nao looking down is about 90 px wide in its 640 x 480 image.
MAX_LINE_WIDTH = 160.0

#: The colour classes of the segmentation, in OpenCV's HSV (hue 0-179, saturation and value
#: 0-255): ``(hue ranges, minimum saturation, maximum saturation, minimum value, maximum
#: value)``. The renderer's colours lie well inside them; sensor noise of a few grey levels
#: does not move a pixel across a boundary.
COLOUR_CLASSES: dict[str, tuple[tuple[tuple[int, int], ...], int, int, int, int]] = {
    "orange": (((0, 17), (172, 179)), 110, 255, 90, 255),
    "yellow": (((19, 38),), 110, 255, 90, 255),
    "blue": (((95, 130),), 110, 255, 50, 255),
    "white": (((0, 179),), 0, 60, 190, 255),
    "dark": (((0, 179),), 0, 90, 0, 110),
}


def _image(image) -> NDArray[np.uint8]:
    if not isinstance(image, np.ndarray) or image.dtype != np.uint8 or image.ndim != 3 \
            or image.shape[2] != 3:
        what = (f"{image.dtype} array of shape {image.shape}" if isinstance(image, np.ndarray)
                else type(image).__name__)
        raise ValueError(f"image must be an RGB uint8 array of shape (height, width, 3), got "
                         f"{what}")
    h, w = image.shape[:2]
    if not (8 <= h <= 10_000 and 8 <= w <= 10_000):
        raise ValueError(f"image must be 8 to 10000 pixels high and wide, got {w} x {h}")
    return image


def colour_mask(image: NDArray[np.uint8], colour: str) -> NDArray[np.bool_]:
    """The pixels of one colour class of :data:`COLOUR_CLASSES` as a boolean mask.

    The classes are ``"orange"``, ``"yellow"``, ``"blue"``, ``"white"`` and ``"dark"``; the
    mask has the shape ``(height, width)``.

    Parameters
    ----------
    image : numpy.ndarray of uint8, shape (height, width, 3)
        RGB image, 8 to 10000 pixels high and wide.
    colour : str
        The colour class: ``"orange"``, ``"yellow"``, ``"blue"``, ``"white"`` or ``"dark"``.

    Returns
    -------
    numpy.ndarray of bool, shape (height, width)
        True where the pixel's HSV values lie in the class's ranges.

    Raises
    ------
    ValueError
        If ``image`` is not an RGB uint8 array of 8 to 10000 pixels high and wide,
        or ``colour`` is not one of the classes.
    """
    img = _image(image)
    v.choice("colour", colour, tuple(COLOUR_CLASSES))
    cv2 = _cv2()
    hsv = cv2.cvtColor(img, cv2.COLOR_RGB2HSV)
    hues, s0, s1, v0, v1 = COLOUR_CLASSES[colour]
    hh, ss, vv = hsv[..., 0], hsv[..., 1], hsv[..., 2]
    hue = np.zeros(hh.shape, bool)
    for lo, hi in hues:
        hue |= (hh >= lo) & (hh <= hi)
    return hue & (ss >= s0) & (ss <= s1) & (vv >= v0) & (vv <= v1)


def _components(mask: NDArray[np.bool_]):
    cv2 = _cv2()
    n, labels, stats, cents = cv2.connectedComponentsWithStats(mask.astype(np.uint8),
                                                               connectivity=8)
    return n, labels, stats, cents


def _sample(plane: NDArray[np.float32], u: Array, w: Array) -> Array:
    """Bilinear samples of ``plane`` at pixel coordinates ``(u, w)`` (any equal shapes)."""
    cv2 = _cv2()
    shape = np.shape(u)
    n = int(np.prod(shape))
    if n == 0:
        return np.zeros(shape)
    cols = 1024 if n > 1024 else max(n, 1)           # remap's maps are below 32767 wide
    rows = -(-n // cols)
    mx = np.zeros(rows * cols, np.float32)
    my = np.zeros(rows * cols, np.float32)
    mx[:n] = np.asarray(u, np.float32).reshape(-1) - 0.5
    my[:n] = np.asarray(w, np.float32).reshape(-1) - 0.5
    out = cv2.remap(plane, mx.reshape(rows, cols), my.reshape(rows, cols), cv2.INTER_LINEAR,
                    borderMode=cv2.BORDER_REPLICATE)
    return out.reshape(-1)[:n].reshape(shape).astype(np.float64)


def _crossing(t: Array, s: Array, level: float, rising: bool) -> float | None:
    """The first position where the profile ``s(t)`` crosses ``level`` (linear interpolation);
    ``rising``: from below to above."""
    d = (s - level) if rising else (level - s)
    idx = np.flatnonzero((d[:-1] < 0) & (d[1:] >= 0))
    if not len(idx):
        return None
    k = int(idx[0])
    f = -d[k] / (d[k + 1] - d[k]) if d[k + 1] != d[k] else 0.0
    return float(t[k] + f * (t[k + 1] - t[k]))


def _inside(img_shape, u, w, margin: float = 0.0):
    h, wd = img_shape[:2]
    return (u >= margin) & (u <= wd - margin) & (w >= margin) & (w <= h - margin)


# =========================================================================== the ball


@dataclass(frozen=True)
class BallDetection:
    """A ball found by :func:`detect_ball`.

    The fitted ellipse's ``centre`` ``(u, v)``, semi-``axes`` ``(a, b)`` (px, ``a >= b``) and
    ``angle`` (rad, major axis from the u axis), ``radius = sqrt(a b)`` (px), the sub-pixel
    ``edge_points`` ``(N, 2)`` it was fitted to, the blob's ``pixels`` and whether it
    ``touches_border`` (then the ball may be cut).

    Parameters
    ----------
    centre : tuple of float
        The fitted ellipse's centre ``(u, v)``, px.
    axes : tuple of float
        Its semi-axes ``(a, b)``, px, ``a >= b``.
    angle : float
        Angle of the major axis from the u axis, rad.
    radius : float
        ``sqrt(a b)``, px.
    edge_points : numpy.ndarray, shape (N, 2)
        The sub-pixel edge points the ellipse was fitted to, px.
    pixels : int
        Number of pixels of the orange blob.
    touches_border : bool
        Whether the ball touches the image border (then it may be cut).
    """

    centre: tuple[float, float]
    axes: tuple[float, float]
    angle: float
    radius: float
    edge_points: Array = field(repr=False)
    pixels: int
    touches_border: bool


def _fit_ellipse(points: Array) -> tuple[tuple[float, float], tuple[float, float], float]:
    cv2 = _cv2()
    (xc, yc), (d1, d2), ang = cv2.fitEllipse(points.astype(np.float32))
    a, b = d1 / 2, d2 / 2
    angle = math.radians(ang)
    if b > a:
        a, b, angle = b, a, angle + math.pi / 2
    angle = (angle + math.pi / 2) % math.pi - math.pi / 2
    return (float(xc), float(yc)), (float(a), float(b)), float(angle)


def detect_ball(image: NDArray[np.uint8], *, min_pixels: int = 6) -> BallDetection:
    """Find the ball: the largest orange blob, its edge to sub-pixel, an ellipse fitted to it.

    The edge points are the 50 % crossings, between the ball's and the background's level, of
    the profile of R - B (which mixes linearly at anti-aliased and blurred edges) along 48 rays
    from the blob's centre; rays without a clear step (contrast below 50 grey levels, e.g.
    against a yellow goal) are dropped. The fit is repeated once from the fitted centre.

    Parameters
    ----------
    image : numpy.ndarray of uint8, shape (height, width, 3)
        RGB image, 8 to 10000 pixels high and wide.
    min_pixels : int, optional
        The smallest blob (pixels, >= 1) that counts as a ball; 6 by default.

    Returns
    -------
    BallDetection
        The fitted ellipse, its edge points, the blob's size and whether it touches the border.

    Raises
    ------
    ValueError
        If ``image`` is not an RGB uint8 array of 8 to 10000 pixels high and wide,
        or ``min_pixels`` is not an integer in [1, 1e7].
    NotDetectedError
        No orange blob of ``min_pixels``, or fewer than 8 rays with a clear edge.
    """
    img = _image(image)
    mp = v.integer("min_pixels", min_pixels, minimum=1, maximum=10_000_000)
    n, labels, stats, cents = _components(colour_mask(img, "orange"))
    if n <= 1:
        raise NotDetectedError("no ball: the image has no orange pixels")
    k = 1 + int(np.argmax(stats[1:, 4]))
    area = int(stats[k, 4])
    if area < mp:
        raise NotDetectedError(f"no ball: the largest orange blob has {area} pixels "
                               f"(min_pixels = {mp})")
    x0, y0, bw, bh = (int(x) for x in stats[k, :4])
    hgt, wid = img.shape[:2]
    border = x0 == 0 or y0 == 0 or x0 + bw == wid or y0 + bh == hgt
    centre = cents[k] + 0.5
    r0 = math.sqrt(area / math.pi)
    plane = img[..., 0].astype(np.float32) - img[..., 2].astype(np.float32)
    theta = np.linspace(0.0, 2 * math.pi, 48, endpoint=False)
    pts = np.empty((0, 2))
    for _ in range(2):
        step = 0.25
        t = np.arange(0.0, 1.6 * r0 + 4.0 + step, step)
        uu = centre[0] + np.cos(theta)[:, None] * t
        ww = centre[1] + np.sin(theta)[:, None] * t
        prof = _sample(plane, uu, ww)
        ok_in = _inside(img.shape, uu, ww)
        inner = t <= max(0.5 * r0, 0.5)
        outer = (t >= r0 + 2.0) & (t <= r0 + 4.0)
        good = ok_in[:, outer].all(axis=1)
        border |= not good.all()
        lvl_a = np.median(prof[:, inner], axis=1)
        lvl_b = np.median(prof[:, outer], axis=1)
        good &= (lvl_a - lvl_b) >= 50.0
        sel = (t >= 0.3 * r0) & (t <= r0 + 2.5)
        ts, ps = t[sel], prof[:, sel]
        dd = 0.5 * (lvl_a + lvl_b)[:, None] - ps        # > 0 once outside the ball
        hit = (dd[:, :-1] < 0) & (dd[:, 1:] >= 0)
        good &= hit.any(axis=1)
        kk = np.argmax(hit, axis=1)
        rows = np.arange(len(theta))
        d0, d1 = dd[rows, kk], dd[rows, np.minimum(kk + 1, len(ts) - 1)]
        frac = np.where(d1 != d0, -d0 / np.where(d1 != d0, d1 - d0, 1.0), 0.0)
        x = ts[kk] + frac * (ts[np.minimum(kk + 1, len(ts) - 1)] - ts[kk])
        found = np.column_stack([centre[0] + np.cos(theta) * x,
                                 centre[1] + np.sin(theta) * x])[good]
        if len(found) < 8:
            raise NotDetectedError(f"no ball: only {len(found)} of 48 rays from the orange blob "
                                   "show a clear edge")
        pts = found
        (cu, cv_), axes, angle = _fit_ellipse(pts)
        if not (all(map(math.isfinite, (cu, cv_, *axes))) and axes[1] > 0):
            raise NotDetectedError("no ball: the edge points fit no ellipse")
        centre = np.array([cu, cv_])
        r0 = math.sqrt(axes[0] * axes[1])
    return BallDetection((float(centre[0]), float(centre[1])), axes, angle, float(r0), pts,
                         area, bool(border))


# =========================================================================== lines


@dataclass(frozen=True)
class DetectedLine:
    """A white line found by :func:`detect_lines`.

    The centreline ``a u + b v + c = 0`` with ``(a, b)`` a unit normal (``line = (a, b, c)``),
    its visible ``endpoints`` ``(2, 2)``, its ``thickness`` (px) and the number of white
    ``pixels`` it was fitted to.

    Parameters
    ----------
    line : tuple of float
        The centreline ``(a, b, c)``, ``(a, b)`` a unit normal.
    endpoints : numpy.ndarray, shape (2, 2)
        The visible ends of the line, px.
    thickness : float
        The line's thickness, px.
    pixels : int
        Number of white pixels it was fitted to.
    """

    line: tuple[float, float, float]
    endpoints: Array = field(repr=False)
    thickness: float
    pixels: int

    @property
    def direction(self) -> Array:
        """Unit direction from ``endpoints[0]`` to ``endpoints[1]``."""
        d = self.endpoints[1] - self.endpoints[0]
        return d / np.linalg.norm(d)

    @property
    def length(self) -> float:
        return float(np.linalg.norm(self.endpoints[1] - self.endpoints[0]))

    def distance(self, points: ArrayLike) -> Array:
        """Signed distances (px) of pixels ``(..., 2)`` from the centreline.

        Parameters
        ----------
        points : array_like, shape (2,) or (N, 2)
            Pixels ``(u, v)``, finite.

        Returns
        -------
        numpy.ndarray
            ``a u + b v + c`` per point, px: a scalar array for one point, shape ``(N,)`` for N.

        Raises
        ------
        ValueError
            If ``points`` is not a finite array of that shape.
        """
        p = v.finite_array("points", points, ndim=(1, 2), last=2)
        a, b, c = self.line
        return p @ np.array([a, b]) + c

    def intersection(self, other: "DetectedLine") -> Array:
        """The pixel where the two centrelines cross (ValueError if they are parallel).

        Parameters
        ----------
        other : DetectedLine
            The other line.

        Returns
        -------
        numpy.ndarray, shape (2,)
            The crossing ``(u, v)``, px.

        Raises
        ------
        ValueError
            If ``other`` is not a :class:`DetectedLine` or is parallel to this line.
        """
        v.instance("other", other, DetectedLine)
        m = np.array([self.line[:2], other.line[:2]])
        if abs(float(np.linalg.det(m))) < 1e-9:
            raise ValueError("other is parallel to this line: no intersection")
        return np.linalg.solve(m, -np.array([self.line[2], other.line[2]]))


def _white_weights(img: NDArray[np.uint8]) -> NDArray[np.float32]:
    """Per pixel, how white it is: the smallest channel rescaled, 0 on the carpet, 1 on a line."""
    m = img.min(axis=2).astype(np.float32)
    return np.clip((m - 70.0) / (235.0 - 70.0), 0.0, 1.0)


def _tls(uu: Array, ww: Array, wt: Array) -> tuple[Array, Array]:
    """Weighted total least squares line through points: (centroid, unit direction)."""
    sw = wt.sum()
    c = np.array([(wt * uu).sum(), (wt * ww).sum()]) / sw
    du, dw = uu - c[0], ww - c[1]
    cov = np.array([[(wt * du * du).sum(), (wt * du * dw).sum()],
                    [(wt * du * dw).sum(), (wt * dw * dw).sum()]]) / sw
    lam, vec = np.linalg.eigh(cov)
    return c, vec[:, 1]


def _fit_band(pu: Array, pw: Array, pwt: Array, c: Array, d: Array, half: float,
              t_lo: float, t_hi: float):
    """Refit a line to the weighted pixels within ``half`` px of it and between the
    along-line positions ``t_lo``, ``t_hi``; returns (centroid, direction, thickness, sel)."""
    n = np.array([-d[1], d[0]])
    for _ in range(3):
        dist = (pu - c[0]) * n[0] + (pw - c[1]) * n[1]
        along = (pu - c[0]) * d[0] + (pw - c[1]) * d[1]
        sel = (np.abs(dist) <= half) & (along >= t_lo) & (along <= t_hi)
        if sel.sum() < 4 or pwt[sel].sum() <= 0:
            return None
        c_new, d_new = _tls(pu[sel], pw[sel], pwt[sel])
        if d_new @ d < 0:
            d_new = -d_new
        # keep the along-line window in the new frame
        shift = (c_new - c) @ d
        t_lo, t_hi = t_lo - shift, t_hi - shift
        c, d = c_new, d_new
        n = np.array([-d[1], d[0]])
        dist = (pu[sel] - c[0]) * n[0] + (pw[sel] - c[1]) * n[1]
        rms = math.sqrt(float((pwt[sel] * dist ** 2).sum() / pwt[sel].sum()))
        thick = max(1.0, math.sqrt(12.0) * rms)
        half = thick / 2 + 1.5
    dist = (pu - c[0]) * n[0] + (pw - c[1]) * n[1]
    along = (pu - c[0]) * d[0] + (pw - c[1]) * d[1]
    sel = (np.abs(dist) <= half) & (along >= t_lo) & (along <= t_hi)
    return c, d, thick, sel


def _pieces(img: NDArray[np.uint8], wmap: NDArray[np.float32],
            max_width: float = 40.0) -> list[tuple]:
    """Strip pieces from the edges of white regions: ``(centre, direction, thickness,
    half_length)``. The edges come from OpenCV's line segment detector on the whiteness map;
    two edges facing each other across white pixels (at most 40 px apart) are the two sides
    of one strip, an edge without a partner is measured across to where the white ends (12 px
    at most). The edges left over then pair across up to ``max_width`` px: the two sides of a
    wide strip (a line close before the camera)."""
    cv2 = _cv2()
    segs = cv2.createLineSegmentDetector().detect((wmap * 255).astype(np.uint8))[0]
    if segs is None:
        return []
    segs = np.asarray(segs, float).reshape(-1, 4) + 0.5          # pixel coordinates
    a, b = segs[:, :2], segs[:, 2:]
    length = np.linalg.norm(b - a, axis=1)
    keep = length >= 3.0
    a, b, length = a[keep], b[keep], length[keep]
    if not len(a):
        return []
    d = (b - a) / length[:, None]
    mid = (a + b) / 2
    n = np.stack([-d[:, 1], d[:, 0]], axis=1)
    side = _sample(wmap, mid[:, 0] + 1.5 * n[:, 0], mid[:, 1] + 1.5 * n[:, 1]) - \
        _sample(wmap, mid[:, 0] - 1.5 * n[:, 0], mid[:, 1] - 1.5 * n[:, 1])
    n = n * np.where(side >= 0, 1.0, -1.0)[:, None]           # n points into the white
    m = len(a)
    used = np.zeros(m, bool)
    pieces = []
    # candidate pairs: antiparallel normals, each on the other's white side, overlapping
    rel = mid[None, :, :] - mid[:, None, :]                    # [i, j] = mid_j - mid_i
    dist = np.einsum("ijk,ik->ij", rel, n)                     # j's midpoint from i's edge
    cosn = n @ n.T
    along = np.einsum("ijk,ik->ij", rel, d)
    overlap = np.minimum(along + length[None, :] / 2, length[:, None] / 2) - \
        np.maximum(along - length[None, :] / 2, -length[:, None] / 2)
    facing = (cosn < -math.cos(math.radians(12))) & (dist > 0.3) & (dist.T > 0.3) & \
        (overlap >= 0.3 * np.minimum(length[:, None], length[None, :]))
    _pair_edges(wmap, np.triu(facing & (dist < 40.0), 1), mid, d, n, length, dist, along,
                overlap, used, pieces)
    left = np.zeros(m, bool)
    # unpaired edges: walk across the white to its far edge, at three places along the edge
    # (at a crossing with another line the white goes on: the three widths then disagree)
    t = np.arange(0.25, 12.0, 0.25)
    for i in np.flatnonzero(~used):
        widths = []
        for f in (-0.25, 0.0, 0.25):
            p0 = mid[i] + f * length[i] * d[i]
            prof = _sample(wmap, p0[0] + t * n[i, 0], p0[1] + t * n[i, 1])
            widths.append(_crossing(t, prof, 0.5, rising=False))
        if any(x is None for x in widths):
            left[i] = True                        # the white goes on: a wide strip's side?
            continue
        if max(widths) - min(widths) > 1.0:
            continue
        x = float(np.median(widths))
        if x < 0.5:
            continue
        pieces.append((mid[i] + n[i] * x / 2, d[i], x, float(length[i] / 2)))
    if max_width > 40.0 and left.sum() >= 2:
        wide = facing & (dist < max_width) & left[:, None] & left[None, :]
        _pair_edges(wmap, np.triu(wide, 1), mid, d, n, length, dist, along, overlap,
                    np.zeros(m, bool), pieces)
    return pieces


def _pair_edges(wmap: NDArray[np.float32], cand: NDArray[np.bool_], mid: Array, d: Array,
                n: Array, length: Array, dist: Array, along: Array, overlap: Array,
                used: NDArray[np.bool_], pieces: list[tuple]) -> None:
    """Pair the candidate edges ``cand[i, j]`` (i < j) with white between them, the longest
    common stretch first, each edge once (``used``); append the strip pieces."""
    ii, jj = np.nonzero(cand)
    if len(ii):
        # white between the two edges: at the middle and a quarter of the overlap either side
        cen = (mid[ii] + mid[jj]) / 2
        q = 0.25 * np.maximum(overlap[ii, jj], 1.0)[:, None] * d[ii]
        between = np.min([_sample(wmap, p[:, 0], p[:, 1]) for p in (cen - q, cen, cen + q)],
                         axis=0)
        order = np.argsort(-overlap[ii, jj])        # the longest common stretch first
        for k in order:
            i, j = int(ii[k]), int(jj[k])
            if used[i] or used[j] or between[k] < 0.5:
                continue
            used[i] = used[j] = True
            dj = d[j] if d[j] @ d[i] > 0 else -d[j]
            dc = (d[i] + dj) / np.linalg.norm(d[i] + dj)
            th = 0.5 * (dist[i, j] + dist[j, i])
            lo = max(-length[i] / 2, along[i, j] - length[j] / 2)
            hi = min(length[i] / 2, along[i, j] + length[j] / 2)
            c = mid[i] + n[i] * th / 2 + d[i] * (lo + hi) / 2
            pieces.append((c, dc, float(th), float(max(hi - lo, 1.0) / 2)))


def _edge_centreline(wmap: NDArray[np.float32], c: Array, d: Array, thick: float,
                     t0: float, t1: float):
    """Refine a thick strip's centreline from its two edges.

    Across the strip, every 2 px along it, the whiteness profile's 50 % crossings on either
    side of the centre are the strip's edges (sub-pixel). A line is fitted to each edge; the
    strip's centreline is the line through their crossing -- the vanishing point that the
    images of parallel ground lines share, so that the centreline of the ground strip passes
    through it too -- and through the middle between the edges halfway along the strip. (The
    mass centre of a strip's image is not that: in perspective the strip is a trapezoid.)
    Returns (centre, direction, thickness) or None if the edges are not found."""
    n = np.array([-d[1], d[0]])
    half = thick / 2 + 3.0
    ts = np.arange(t0 + 1.0, t1 - 1.0, 2.0)
    if len(ts) < 4:
        return None
    ss = np.arange(-half, half + 0.25, 0.25)
    uu = c[0] + ts[:, None] * d[0] + ss[None, :] * n[0]
    ww = c[1] + ts[:, None] * d[1] + ss[None, :] * n[1]
    prof = _sample(wmap, uu, ww)
    centre = np.argmin(np.abs(ss))
    edges: list[list[Array]] = [[], []]
    for k in range(len(ts)):
        pr = prof[k]
        peak = float(pr[max(0, centre - 2):centre + 3].max())
        if peak < 0.6 or pr[0] > 0.3 or pr[-1] > 0.3:   # no clean strip here (a crossing)
            continue
        level = 0.5 * (peak + 0.5 * (pr[0] + pr[-1]))
        right = _crossing(ss[centre:], pr[centre:], level, rising=False)
        left = _crossing(-ss[centre::-1], pr[centre::-1], level, rising=False)
        if right is None or left is None:
            continue
        base = c + ts[k] * d
        edges[0].append(base - left * n)
        edges[1].append(base + right * n)
    if min(len(e) for e in edges) < 4:
        return None
    fits = []
    for e in edges:
        e = np.array(e)
        ce, de = _tls(e[:, 0], e[:, 1], np.ones(len(e)))
        r = (e - ce) @ np.array([-de[1], de[0]])
        keep = np.abs(r) <= max(0.5, 3 * np.median(np.abs(r)))
        if keep.sum() < 4:
            return None
        ce, de = _tls(e[keep, 0], e[keep, 1], np.ones(int(keep.sum())))
        fits.append((ce, de if de @ d > 0 else -de))
    (ca, da), (cb, db) = fits
    mid = c + 0.5 * (t0 + t1) * d
    pa = ca + ((mid - ca) @ da) * da                  # the edges' points beside mid
    pb = cb + ((mid - cb) @ db) * db
    m = 0.5 * (pa + pb)
    width = float(np.linalg.norm(pb - pa))
    det = da[0] * (-db[1]) - da[1] * (-db[0])
    if abs(det) > 1e-9:
        s_ = np.linalg.solve(np.array([[da[0], -db[0]], [da[1], -db[1]]]), cb - ca)
        vp = ca + s_[0] * da
        dc = m - vp if np.linalg.norm(m - vp) > 1e-9 else d
        dc = dc / np.linalg.norm(dc)
        if dc @ d < 0:
            dc = -dc
        if np.linalg.norm(vp - m) < 4 * (t1 - t0):    # a near crossing: edges unreliable
            dc = (da + db) / np.linalg.norm(da + db)
    else:
        dc = (da + db) / np.linalg.norm(da + db)
    return m, dc, width


def detect_lines(image: NDArray[np.uint8], *, min_length: float = 10.0,
                 max_width: float = MAX_LINE_WIDTH) -> tuple[DetectedLine, ...]:
    """Find the white lines: edge segments, paired into strips, merged into lines.

    Each line is fitted to its strip's pixels. The whiteness of the pixels near white ones
    (:func:`colour_mask`: low saturation, high value; the smallest channel rescaled as a weight,
    so that anti-aliased edges count in part) gives edge segments (OpenCV's line segment
    detector, LSD). Two edges facing each other across white pixels are the sides of one strip
    piece; collinear pieces are merged into a line, longest first; each line is then fitted by
    weighted total least squares to the white pixels of its band (its thickness estimated from
    their spread), and its extent is that of its white pixels. Lines shorter than
    ``min_length`` px are dropped. Longest first. Edges up to 40 px apart pair first; the
    edges left over then pair across up to ``max_width`` px (a line close before the camera
    is wide: a Nao looking down sees a 5 cm line 50 to 90 px wide).

    Parameters
    ----------
    image : numpy.ndarray of uint8, shape (height, width, 3)
        RGB image, 8 to 10000 pixels high and wide.
    min_length : float, optional
        The shortest line kept, px, in [2, 1e5]; 10 by default.
    max_width : float, optional
        The widest line looked for, px, in [40, 1e4]; :data:`MAX_LINE_WIDTH` (160) by
        default. A wider line is not found (the message names this limit).

    Returns
    -------
    tuple of DetectedLine
        The lines, longest first.

    Raises
    ------
    ValueError
        If ``image`` is not an RGB uint8 array of 8 to 10000 pixels high and wide,
        or ``min_length`` or ``max_width`` is out of range.
    NotDetectedError
        No white line of ``min_length`` px (and at most ``max_width`` px wide).
    """
    img = _image(image)
    ml = v.in_range("min_length", min_length, 2.0, 1e5)
    mw = v.in_range("max_width", max_width, 40.0, 1e4)
    cv2 = _cv2()
    mask = colour_mask(img, "white")
    if mask.sum() < 4:
        raise NotDetectedError("no lines: the image has no white pixels")
    near = cv2.dilate(mask.astype(np.uint8), np.ones((3, 3), np.uint8)) > 0
    wmap = (_white_weights(img) * near).astype(np.float32)
    pieces = _pieces(img, wmap, mw)
    if not pieces:
        raise NotDetectedError(f"no lines: the white pixels have no straight edges that pair "
                               f"into a line at most max_width = {mw:g} px wide")
    rows, cols = np.nonzero(near)
    pu, pw = cols + 0.5, rows + 0.5
    pwt = wmap[rows, cols].astype(float)
    order = sorted(range(len(pieces)), key=lambda k: -pieces[k][3])
    used = [False] * len(pieces)
    lines: list[DetectedLine] = []
    for s in order:
        if used[s]:
            continue
        c, d, th, hl = pieces[s]
        nrm = np.array([-d[1], d[0]])
        lo, hi = -hl, hl
        for k in order:                           # collinear pieces join
            if used[k] or k == s:
                continue
            ck, dk, thk, hlk = pieces[k]
            ends = np.array([ck - hlk * dk, ck + hlk * dk])
            tol = max(1.5, 0.25 * max(th, thk))
            if abs(float(dk @ nrm)) <= math.sin(math.radians(4)) and \
                    np.all(np.abs((ends - c) @ nrm) <= tol):
                used[k] = True
                ta = (ends - c) @ d
                lo, hi = min(lo, float(ta.min())), max(hi, float(ta.max()))
                th = max(th, thk)
        used[s] = True
        fit = _fit_band(pu, pw, pwt, c, d, th / 2 + 1.5, lo - 2.0, hi + 2.0)
        if fit is None:
            continue
        c, d, thick, sel = fit
        t = (pu[sel] - c[0]) * d[0] + (pw[sel] - c[1]) * d[1]
        strong = pwt[sel] >= 0.5
        if strong.sum() < 3:
            continue
        t0, t1 = np.percentile(t[strong], [0.5, 99.5])
        # the strip's visible extent: its white pixels continue past the edge pieces (LSD
        # stops short of a corner, where the edge turns): follow them while they are dense
        n = np.array([-d[1], d[0]])
        band = (np.abs((pu - c[0]) * n[0] + (pw - c[1]) * n[1]) <= thick / 2 + 0.5) & \
            (pwt >= 0.5)
        tb = np.sort((pu[band] - c[0]) * d[0] + (pw[band] - c[1]) * d[1])
        if len(tb):
            gaps = np.flatnonzero(np.diff(tb) > 1.5)
            starts = np.concatenate([[0], gaps + 1])
            stops = np.concatenate([gaps, [len(tb) - 1]])
            for a0, b0 in zip(starts, stops):
                if tb[a0] <= t0 + 1.0 and tb[b0] >= t1 - 1.0:
                    t0, t1 = min(t0, float(tb[a0])), max(t1, float(tb[b0]))
                    break
        if t1 - t0 < ml:
            continue
        if t1 - t0 > 1.5 * (hi - lo) + 4.0:       # grown: refit over the whole extent
            fit = _fit_band(pu, pw, pwt, c, d, thick / 2 + 1.5, t0 - 1.0, t1 + 1.0)
            if fit is None:
                continue
            c2, d, thick, sel = fit
            shift = (c2 - c) @ d
            c, t0, t1 = c2, t0 - shift, t1 - shift
            n = np.array([-d[1], d[0]])
        tt = np.linspace(t0, t1, max(int(t1 - t0), 4))
        on = float(np.median(_sample(wmap, c[0] + tt * d[0], c[1] + tt * d[1])))
        off = max(float(np.median(_sample(wmap, c[0] + tt * d[0] + sg * (thick / 2 + 2) * n[0],
                                          c[1] + tt * d[1] + sg * (thick / 2 + 2) * n[1])))
                  for sg in (-1.0, 1.0))
        if on < 0.25 or on - off < 0.2:            # a band between two lines, not a line
            continue
        if thick >= 3.0:                           # thick: the centreline from the edges
            ref = _edge_centreline(wmap, c, d, thick, t0, t1)
            if ref is not None:
                c2, d2, thick2 = ref
                ends = np.array([c + t0 * d, c + t1 * d])
                c, d, thick = c2, d2, thick2
                t0, t1 = sorted(float(x) for x in (ends - c) @ d)
                n = np.array([-d[1], d[0]])
        lines.append(DetectedLine((float(n[0]), float(n[1]), float(-n @ c)),
                                  np.array([c + t0 * d, c + t1 * d]), float(thick),
                                  int(sel.sum())))
    merged: list[DetectedLine] = []
    for ln in sorted(lines, key=lambda x: -x.length):
        if not any(abs(float(np.dot(ln.line[:2], m.line[:2]))) > math.cos(math.radians(6)) and
                   np.all(np.abs(m.distance(ln.endpoints)) <= max(2.5, m.thickness / 2 + 1.5))
                   for m in merged):
            merged.append(ln)
    if not merged:
        raise NotDetectedError(f"no lines: no white line of at least min_length = {ml:g} px "
                               f"(and at most max_width = {mw:g} px wide)")
    return tuple(merged)


@dataclass(frozen=True)
class DetectedCorner:
    """A corner of two detected lines (:func:`detect_corners`).

    Its ``kind`` (``"L"``: both lines end there, ``"T"``: one does, ``"X"``: they cross), the
    corner ``point`` (the centrelines' intersection, px), and for an L the points ``p2``,
    ``p3`` (the lines' far ends) ordered as the thesis numbers them (fig. 2.5;
    :func:`worldmodel.vision.reference.order_corner_points` in the pixel frame), so that
    ``pixels = (point, p2, p3)`` feeds :func:`worldmodel.vision.reference.tilt_from_corner`.
    For T and X corners ``p2``, ``p3`` are the far ends of the two lines, unordered. ``lines``
    are the indices of the two lines in the list they came from.

    Parameters
    ----------
    kind : str
        ``"L"``, ``"T"`` or ``"X"``.
    point : tuple of float
        The corner point, px.
    p2, p3 : tuple of float
        The lines' far ends, px (ordered as in fig. 2.5 for an L).
    lines : tuple of int
        Indices of the two lines in the list of :func:`detect_lines`.
    """

    kind: str
    point: tuple[float, float]
    p2: tuple[float, float]
    p3: tuple[float, float]
    lines: tuple[int, int]

    @property
    def pixels(self) -> Array:
        """``(3, 2)``: the corner point, p2, p3."""
        return np.array([self.point, self.p2, self.p3])


def detect_corners(image: NDArray[np.uint8], *, min_angle: float = math.radians(10),
                   min_length: float = 10.0) -> tuple[DetectedCorner, ...]:
    """The corners where detected lines meet (§2.2.2).

    Intersections of two lines at an angle of at least ``min_angle`` (rad) that lie within both
    lines' extent, up to a margin of the two strips' mean thickness divided by the sine of their
    angle, plus 2 px (the stretch where one strip runs inside the other's band). A line ends at
    the corner if the corner lies within that margin of its end. L corners first, then T, then
    X; of corners closer than the lines' thickness plus 3 px only the one of the longest lines
    is kept. The default ``min_angle`` is 10°: a right-angled corner seen from inside or
    outside, at a camera height of 15 cm, is a very flat angle in the image.

    Parameters
    ----------
    image : numpy.ndarray of uint8, shape (height, width, 3)
        RGB image, 8 to 10000 pixels high and wide.
    min_angle : float, optional
        The smallest angle between two lines that meet, rad, in (0, pi/2); 10° by default.
    min_length : float, optional
        The shortest line used, px (as for :func:`detect_lines`); 10 by default.

    Returns
    -------
    tuple of DetectedCorner
        The corners: L first, then T, then X.

    Raises
    ------
    ValueError
        If ``image`` is not an RGB uint8 array of 8 to 10000 pixels high and wide,
        or ``min_angle`` or ``min_length`` is out of range.
    NotDetectedError
        No lines, or no two lines meeting.
    """
    from worldmodel.vision.reference import order_corner_points

    lines = detect_lines(image, min_length=min_length)
    ma = v.in_range("min_angle", min_angle, 0.0, math.pi / 2, closed=False)
    out = []
    for i in range(len(lines)):
        for j in range(i + 1, len(lines)):
            A, B = lines[i], lines[j]
            if abs(float(np.dot(A.line[:2], B.line[:2]))) > math.cos(ma):
                continue
            P = A.intersection(B)
            # near the crossing each strip runs inside the other's band for a stretch that
            # grows as the angle between them shrinks: that much of the extent is uncertain
            sin_ab = math.sqrt(max(0.0, 1.0 - float(np.dot(A.line[:2], B.line[:2])) ** 2))
            gap = (A.thickness + B.thickness) / 2 / max(sin_ab, 0.1) + 2.0
            ends = []
            for L, other in ((A, B), (B, A)):
                t = (P - L.endpoints[0]) @ L.direction
                if t < -gap or t > L.length + gap:
                    ends = None
                    break
                at_end = min(abs(t), abs(t - L.length)) <= gap
                far = L.endpoints[1] if abs(t) < abs(t - L.length) else L.endpoints[0]
                ends.append((at_end, far))
            if ends is None:
                continue
            n_end = sum(e[0] for e in ends)
            kind = {2: "L", 1: "T", 0: "X"}[n_end]
            p2, p3 = ends[0][1], ends[1][1]
            if kind == "L":
                try:
                    _, p2, p3 = order_corner_points(P, p2, p3, frame="pixel")
                except ValueError:
                    continue
            out.append(DetectedCorner(kind, (float(P[0]), float(P[1])),
                                      (float(p2[0]), float(p2[1])),
                                      (float(p3[0]), float(p3[1])), (i, j)))
    if not out:
        raise NotDetectedError(f"no corners: {len(lines)} line(s), none meeting another")
    # one corner per place: of corners closer than the lines' thickness plus 3 px, the one of
    # the longest lines (a short piece where a corner's outer edge turns makes spurious ones)
    def strength(c: DetectedCorner) -> float:
        return min(lines[c.lines[0]].length, lines[c.lines[1]].length)

    kept: list[DetectedCorner] = []
    for c in sorted(out, key=lambda c: ("LTX".index(c.kind), -strength(c))):
        r = max(lines[c.lines[0]].thickness, lines[c.lines[1]].thickness) + 3.0
        if all(math.dist(c.point, k.point) > r for k in kept):
            kept.append(c)
    return tuple(kept)


@dataclass(frozen=True)
class GridDetection:
    """The calibration grid of fig. 2.14 in the image (:func:`detect_grid`).

    Its two families of lines, each ordered across the grid, the ``vertices`` ``(n1, n2, 2)``
    (px) where line ``i`` of the first family meets line ``j`` of the second, and ``valid``
    ``(n1, n2)``: whether that crossing lies on both lines' visible extent.

    Parameters
    ----------
    lines1 : tuple of DetectedLine
        The first family of lines, ordered across the grid (``n1`` lines).
    lines2 : tuple of DetectedLine
        The second family, ordered across the grid (``n2`` lines).
    vertices : numpy.ndarray, shape (n1, n2, 2)
        Where line ``i`` of the first family meets line ``j`` of the second, px.
    valid : numpy.ndarray of bool, shape (n1, n2)
        Whether that crossing lies on both lines' visible extent.
    """

    lines1: tuple[DetectedLine, ...]
    lines2: tuple[DetectedLine, ...]
    vertices: Array = field(repr=False)
    valid: NDArray[np.bool_] = field(repr=False)


def _on_extent(L: DetectedLine, other: DetectedLine, P: Array) -> bool:
    t = float((P - L.endpoints[0]) @ L.direction)
    gap = other.thickness / 2 + 3.0
    return -gap <= t <= L.length + gap


def detect_grid(image: NDArray[np.uint8], *, min_length: float = 10.0) -> GridDetection:
    """The calibration grid: the detected lines that cross others within both lines' extent.

    They are split into the grid's two directions and ordered across each, with their
    crossings. Two lines of one direction never cross on the grid, two of different directions
    always do (their images converge in perspective, so the split is made by crossing, not by
    angle): the directions are the two colours of the graph "crosses within both extents" (its
    largest connected part). Each direction is ordered by where its lines meet the line of the
    other direction that crosses most of them. Lines that cross nothing (a field line beyond
    the grid) are left out.

    Parameters
    ----------
    image : numpy.ndarray of uint8, shape (height, width, 3)
        RGB image, 8 to 10000 pixels high and wide.
    min_length : float, optional
        The shortest line used, px (as for :func:`detect_lines`); 10 by default.

    Returns
    -------
    GridDetection
        The two families of lines and their crossings.

    Raises
    ------
    ValueError
        If ``image`` is not an RGB uint8 array of 8 to 10000 pixels high and wide,
        or ``min_length`` is out of range.
    NotDetectedError
        No white line, or fewer than two lines in either direction.
    """
    lines = list(detect_lines(image, min_length=min_length))
    m = len(lines)
    cross = np.zeros((m, m), bool)
    pts = np.zeros((m, m, 2))
    for i in range(m):
        for j in range(i + 1, m):
            A, B = lines[i], lines[j]
            if abs(float(np.dot(A.line[:2], B.line[:2]))) > math.cos(math.radians(10)):
                continue
            P = A.intersection(B)
            pts[i, j] = pts[j, i] = P
            cross[i, j] = cross[j, i] = _on_extent(A, B, P) and _on_extent(B, A, P)
    # the largest connected part of the crossing graph, two-coloured by breadth-first search
    colour = np.full(m, -1)
    best: list[int] = []
    for start in range(m):
        if colour[start] >= 0 or not cross[start].any():
            continue
        colour[start] = 0
        queue, part = [start], [start]
        while queue:
            i = queue.pop(0)
            for j in np.flatnonzero(cross[i]):
                if colour[j] < 0:
                    colour[j] = 1 - colour[i]
                    queue.append(int(j))
                    part.append(int(j))
        if len(part) > len(best):
            best = part
    fams = [[i for i in best if colour[i] == 0], [i for i in best if colour[i] == 1]]
    if min(len(f) for f in fams) < 2:
        raise NotDetectedError(f"no grid: {len(fams[0])} and {len(fams[1])} crossing lines in "
                               "its two directions")
    ordered = []
    for f, g in ((fams[0], fams[1]), (fams[1], fams[0])):
        ref_line = max(g, key=lambda j: int(cross[j, f].sum()))
        R = lines[ref_line]
        pos = [float((lines[i].intersection(R) - R.endpoints[0]) @ R.direction)
               if abs(float(np.dot(lines[i].line[:2], R.line[:2]))) < 0.999 else 0.0
               for i in f]
        ordered.append([f[k] for k in np.argsort(pos)])
    f1, f2 = ordered
    vx = np.array([[pts[i, j] for j in f2] for i in f1])
    ok = np.array([[cross[i, j] for j in f2] for i in f1])
    return GridDetection(tuple(lines[i] for i in f1), tuple(lines[j] for j in f2), vx, ok)


# =========================================================================== goal posts


@dataclass(frozen=True)
class PostDetection:
    """A goal post found by :func:`detect_posts`.

    Its ``colour``, the sub-pixel ``top`` and ``foot`` on its axis (px), its ``width`` (px) and
    whether the top or the foot lies at the image border (``touches_border``: then the post is
    cut and its height unknown).

    Parameters
    ----------
    colour : str
        ``"yellow"`` or ``"blue"``.
    top : tuple of float
        The post's top on its axis, px.
    foot : tuple of float
        The post's foot on its axis, px.
    width : float
        The post's width, px.
    touches_border : bool
        Whether the top or the foot lies at the image border.
    """

    colour: str
    top: tuple[float, float]
    foot: tuple[float, float]
    width: float
    touches_border: bool

    @property
    def height(self) -> float:
        """The post's image height :math:`h_I` (px), top to foot."""
        return float(math.dist(self.top, self.foot))


def _colourness(img: NDArray[np.uint8], colour: str) -> NDArray[np.float32]:
    f = img.astype(np.float32)
    if colour == "yellow":
        return (f[..., 0] + f[..., 1]) / 2 - f[..., 2]
    return f[..., 2] - (f[..., 0] + f[..., 1]) / 2


def detect_posts(image: NDArray[np.uint8], colour: str, *,
                 min_pixels: int = 12) -> tuple[PostDetection, ...]:
    """Find the posts of the goals of one colour (``"yellow"`` or ``"blue"``), left to right.

    In every blob of the colour of at least ``min_pixels``, a post is a run of columns that
    reach below 60 % of the blob's height (the crossbar only spans its top). The post's axis is
    a line fitted through the centres of its rows below the bar; top and foot are the 50 %
    crossings of a colour-minus-background profile sampled along the axis, at both ends.

    Parameters
    ----------
    image : numpy.ndarray of uint8, shape (height, width, 3)
        RGB image, 8 to 10000 pixels high and wide.
    colour : str
        ``"yellow"`` or ``"blue"``.
    min_pixels : int, optional
        The smallest blob (pixels, in [1, 1e7]) searched for posts; 12 by default.

    Returns
    -------
    tuple of PostDetection
        The posts, left to right (by the foot's ``u``).

    Raises
    ------
    ValueError
        If ``image`` is not an RGB uint8 array of 8 to 10000 pixels high and wide,
        ``colour`` is not ``"yellow"`` or ``"blue"``, or ``min_pixels`` is out of range.
    NotDetectedError
        No blob of the colour, or no post in it.
    """
    img = _image(image)
    v.choice("colour", colour, ("yellow", "blue"))
    mp = v.integer("min_pixels", min_pixels, minimum=1, maximum=10_000_000)
    mask = colour_mask(img, colour)
    n, labels, stats, _ = _components(mask)
    plane = _colourness(img, colour)
    hgt, wid = img.shape[:2]
    posts: list[PostDetection] = []
    for k in range(1, n):
        if stats[k, 4] < mp:
            continue
        x0, y0, bw, bh = (int(x) for x in stats[k, :4])
        comp = labels[y0:y0 + bh, x0:x0 + bw] == k
        has = comp.any(axis=0)
        bottom = np.where(has, bh - 1 - np.argmax(comp[::-1], axis=0), -1)
        tall = bottom >= 0.6 * bh
        for a, b in true_runs(tall):
            cols = comp[:, a:b]
            width = cols.sum(axis=1)
            med = float(np.median(width[width > 0])) if np.any(width > 0) else 0.0
            # the rows below the crossbar (and 3 px clear of it: where bar and post meet,
            # the blob widens towards the goal's inside), above the foot's edge
            beside = comp[:, max(a - 3, 0):a].any(axis=1) | comp[:, b:b + 3].any(axis=1)
            bar = np.flatnonzero(beside[:int(0.6 * bh)])     # the crossbar reaches out
            below = bar.max() + 4 if len(bar) else 0
            ys = np.flatnonzero((width > 0) & (width <= 1.5 * med + 1))
            ys = ys[(ys >= below) & (ys < ys.max())] if len(ys) else ys
            if len(ys) < 3:
                continue
            # each row's centre: the colour-weighted mean over the post's columns and 5 px
            # either side (the anti-aliased edges count in part: sub-pixel)
            lo_c, hi_c = max(x0 + a - 5, 0), min(x0 + b + 5, wid)
            inner_lvl = float(np.median(plane[y0 + ys][:, x0 + a:x0 + b][cols[ys]]))
            xs = []
            for y in ys:
                row = plane[y0 + y, lo_c:hi_c].astype(float)
                bg = float(np.median(np.concatenate([row[:2], row[-2:]])))
                wgt = np.clip((row - bg) / max(inner_lvl - bg, 1e-6), 0.0, 1.0)
                xs.append(float((wgt * (np.arange(lo_c, hi_c) + 0.5)).sum() / wgt.sum())
                          if wgt.sum() > 0 else float(np.flatnonzero(cols[y]).mean() + 0.5
                                                      + x0 + a))
            xs = np.array(xs)
            vs = ys + y0 + 0.5
            m, c = np.polyfit(vs, xs, 1)              # axis: u = m v + c
            d = np.array([m, 1.0]) / math.hypot(m, 1.0)
            mid = np.array([m * vs.mean() + c, vs.mean()])
            half = (bh + 6) / d[1]
            t = np.arange(-half, half, 0.25)
            uu, ww = mid[0] + t * d[0], mid[1] + t * d[1]
            prof = _sample(plane, uu, ww)
            ok = _inside(img.shape, uu, ww)
            inner = np.abs(t) <= 0.25 * (vs.max() - vs.min()) + 0.5
            lvl_in = float(np.median(prof[inner]))
            top_part, foot_part = t < -0.5 * bh - 1, t > 0.5 * bh + 1
            ends = []
            border = False
            for part, sign in ((top_part, -1), (foot_part, 1)):
                outside = part & ok & (np.abs(t) >= (bh / 2 + 2) / d[1])
                if not outside.any():
                    border = True
                    lvl_out = lvl_in - 100.0
                else:
                    lvl_out = float(np.median(prof[outside]))
                seg = (np.sign(t) == sign) | (np.abs(t) < 0.5)
                ts, ps = t[seg], prof[seg]
                if sign < 0:
                    ts, ps = ts[::-1], ps[::-1]
                x = _crossing(np.abs(ts), ps, 0.5 * (lvl_in + lvl_out), rising=False)
                if x is None or not ok[np.argmin(np.abs(t - sign * x))]:
                    border = True
                    x = float(np.abs(ts[ok[seg][::-1] if sign < 0 else ok[seg]]).max()) \
                        if np.any(ok[seg]) else 0.0
                ends.append(mid + sign * x * d)
            top, foot = ends
            if foot[1] <= top[1]:
                continue
            posts.append(PostDetection(colour, (float(top[0]), float(top[1])),
                                       (float(foot[0]), float(foot[1])),
                                       float(med), bool(border or top[1] < 1.0
                                                        or foot[1] > hgt - 1.0)))
    if not posts:
        raise NotDetectedError(f"no {colour} post in the image")
    return tuple(sorted(posts, key=lambda p: p.foot[0]))


# =========================================================================== another robot


@dataclass(frozen=True)
class RobotDetection:
    """Another robot found by :func:`detect_robot`.

    Its ``foot`` point (px), the blob's bounding ``box`` ``(u0, v0, u1, v1)`` and ``pixels``.

    Parameters
    ----------
    foot : tuple of float
        The foot point ``(u, v)``, px.
    box : tuple of float
        The dark blob's bounding box ``(u0, v0, u1, v1)``, px.
    pixels : int
        Number of pixels of the blob.
    """

    foot: tuple[float, float]
    box: tuple[float, float, float, float]
    pixels: int


def detect_robot(image: NDArray[np.uint8], *, min_pixels: int = 20) -> RobotDetection:
    """Find another robot (the largest dark blob) and its foot point.

    The blob's lowest edge: per column its lowest pixel; the columns within
    ``max(2, 10 %`` of the blob's height) of the lowest form the base, whose middle column is
    the foot's ``u``; the foot's ``v`` is the 50 % crossing of the luminance from the robot's
    level to the ground's below it, in that column (sub-pixel).

    Parameters
    ----------
    image : numpy.ndarray of uint8, shape (height, width, 3)
        RGB image, 8 to 10000 pixels high and wide.
    min_pixels : int, optional
        The smallest dark blob (pixels, in [1, 1e7]) that counts as a robot; 20 by default.

    Returns
    -------
    RobotDetection
        The foot point, the blob's bounding box and its size.

    Raises
    ------
    ValueError
        If ``image`` is not an RGB uint8 array of 8 to 10000 pixels high and wide,
        or ``min_pixels`` is out of range.
    NotDetectedError
        No dark blob of ``min_pixels``.
    """
    img = _image(image)
    mp = v.integer("min_pixels", min_pixels, minimum=1, maximum=10_000_000)
    n, labels, stats, _ = _components(colour_mask(img, "dark"))
    if n <= 1:
        raise NotDetectedError("no robot: the image has no dark pixels")
    k = 1 + int(np.argmax(stats[1:, 4]))
    if stats[k, 4] < mp:
        raise NotDetectedError(f"no robot: the largest dark blob has {int(stats[k, 4])} pixels "
                               f"(min_pixels = {mp})")
    x0, y0, bw, bh = (int(x) for x in stats[k, :4])
    comp = labels[y0:y0 + bh, x0:x0 + bw] == k
    has = comp.any(axis=0)
    bottom = np.where(has, bh - 1 - np.argmax(comp[::-1], axis=0), -1)
    base = bottom >= bottom.max() - max(2.0, 0.1 * bh)
    a, b = longest_true_run(base)
    u = x0 + (a + b) / 2
    f = img.astype(np.float32)
    lum = 0.299 * f[..., 0] + 0.587 * f[..., 1] + 0.114 * f[..., 2]
    # the base's ends to sub-pixel: 50 % crossings of the luminance along a row 2 px above
    # the lowest edge, from the base's middle outwards to the ground beside the robot
    vrow = y0 + float(np.median(bottom[a:b])) - 1.5
    if vrow > y0 + 1 and b - a >= 3:
        span = np.arange(0.0, (b - a) / 2 + 6.0, 0.25)
        ends = []
        for sgn in (-1.0, 1.0):
            uu = u + sgn * span
            prof = _sample(lum, uu, np.full_like(uu, vrow + 0.5))
            inner = float(np.median(prof[span <= max(1.0, (b - a) / 4)]))
            outer = float(np.median(prof[span >= (b - a) / 2 + 3.0]))
            x = _crossing(span, prof, 0.5 * (inner + outer), rising=outer > inner)
            ends.append(None if x is None else u + sgn * x)
        if None not in ends and ends[1] > ends[0]:
            u = 0.5 * (ends[0] + ends[1])
    vb = y0 + float(bottom[int((a + b) // 2)]) + 0.5
    t = np.arange(vb - min(8.0, bh / 2), vb + 6.0, 0.25)
    prof = _sample(lum, np.full_like(t, u), t)
    inside = t <= vb - min(3.0, bh / 3)
    below = t >= vb + 3.0
    vf = _crossing(t, prof, 0.5 * (float(np.median(prof[inside])) + float(np.median(prof[below]))),
                   rising=True) if inside.any() and below.any() else None
    if vf is None:
        vf = vb + 0.5
    return RobotDetection((float(u), float(vf)), (float(x0), float(y0), float(x0 + bw),
                                                  float(y0 + bh)), int(stats[k, 4]))


# =========================================================================== the image on the ground


def ground_image(image: NDArray[np.uint8], camera: Camera, x_range: tuple[float, float],
                 y_range: tuple[float, float], step: float = 5.0) -> NDArray[np.uint8]:
    """The image projected onto the ground with a camera matrix (§2.4.1, figs. 2.14, 2.15).

    Every ground point ``(x, y, 0)`` of a raster over ``x_range`` x ``y_range`` (robot frame,
    mm, spacing ``step``) is projected into the image with ``camera`` ((2.8), (2.1)) and takes
    the colour found there (bilinear); points not in front of the camera or outside the image
    are white. With the true camera the ground appears undistorted; with a wrong one the
    picture is what that matrix believes the ground looks like. Row ``i`` is
    ``x = x_range[1] - i step`` (ahead at the top), column ``j`` is ``y = y_range[1] - j step``
    (left at the left): ``imshow(..., extent=(y1, y0, x0, x1))`` shows it as seen from above.

    Parameters
    ----------
    image : numpy.ndarray of uint8, shape (height, width, 3)
        RGB image, 8 to 10000 pixels high and wide.
    camera : Camera
        The camera matrix to project with (intrinsics and pose, robot frame).
    x_range : tuple of float
        ``(x0, x1)``, the raster's extent ahead, robot frame, mm, ``x0 <= x1``, within 1e6.
    y_range : tuple of float
        ``(y0, y1)``, the raster's extent to the left, robot frame, mm, ``y0 <= y1``, within 1e6.
    step : float, optional
        The raster's spacing, mm, > 0; 5 by default. The raster has at most 4 000 000 points.

    Returns
    -------
    numpy.ndarray of uint8, shape (nx, ny, 3)
        The RGB image of the ground, ``nx = int((x1 - x0) / step + 1)`` rows,
        ``ny = int((y1 - y0) / step + 1)`` columns.

    Raises
    ------
    ValueError
        If ``image`` is not an RGB uint8 array of 8 to 10000 pixels high and wide,
        ``camera`` is not a :class:`~worldmodel.vision.camera.Camera`, or the ranges
        or ``step`` are out of range or give too large a raster.
    """
    img = _image(image)
    cam = v.instance("camera", camera, Camera, "a worldmodel Camera")
    x0, x1 = v.ordered_pair("x_range[0]", v.pair("x_range", x_range)[0], "x_range[1]",
                            v.pair("x_range", x_range)[1])
    y0, y1 = v.ordered_pair("y_range[0]", v.pair("y_range", y_range)[0], "y_range[1]",
                            v.pair("y_range", y_range)[1])
    st = v.positive_scalar("step", step)
    if max(abs(x0), abs(x1), abs(y0), abs(y1)) > 1e6:
        raise ValueError(f"x_range and y_range must lie within 1e6 mm, got {(x0, x1)!r}, "
                         f"{(y0, y1)!r}")
    fx, fy = (x1 - x0) / st + 1, (y1 - y0) / st + 1
    if not fx * fy <= 4_000_000:
        raise ValueError(f"x_range, y_range and step = {st!r} give a raster of {fx:.3g} x "
                         f"{fy:.3g} points (at most 4 000 000)")
    nx, ny = int(fx), int(fy)
    xs = x1 - st * np.arange(nx)
    ys = y1 - st * np.arange(ny)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    pts = np.stack([X, Y, np.zeros_like(X)], axis=-1).reshape(-1, 3)
    pc = (pts - cam.pose.omega) @ cam.rotation
    front = pc[:, 0] > 1.0
    k = cam.intrinsics
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(front, k.cx - k.fx * pc[:, 1] / pc[:, 0], -1.0)
        w = np.where(front, k.cy - k.fy * pc[:, 2] / pc[:, 0], -1.0)
    ok = front & (u >= 0) & (u <= k.width) & (w >= 0) & (w <= k.height)
    out = np.full((nx * ny, 3), 255.0)
    f = img.astype(np.float32)
    for ch in range(3):
        out[ok, ch] = _sample(f[..., ch], u[ok], w[ok])
    return np.clip(np.round(out), 0, 255).astype(np.uint8).reshape(nx, ny, 3)
