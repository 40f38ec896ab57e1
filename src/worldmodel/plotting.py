"""Drawing helpers for the book's figures.

Every picture is computed from the package's own geometry (:mod:`worldmodel.vision.camera`): the
helpers only decide how to draw. The chapters show the computation; these functions keep the
styling in one place. The interactive figures (sliders, explorers) and the readability check
are the book's tooling, in :mod:`worldmodel.book`; nothing computational imports this module.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from numpy.typing import ArrayLike, NDArray

from worldmodel.vision.camera import Camera, pinhole_project
from worldmodel.core.exceptions import HorizonError
from worldmodel.core.sequences import true_runs

if TYPE_CHECKING:
    from worldmodel.constraints.intervals import BoxUnion

__all__ = [
    "ground_grid_polylines", "project_polyline", "draw_image_frame", "draw_camera_view",
    "draw_ground_view", "draw_frame_3d", "draw_pinhole_model", "draw_frames_and_horizon",
    "camera_explorer_figure", "draw_ball_geometry", "draw_landmark_geometry",
    "draw_corner_geometry", "draw_neck_geometry", "draw_boxes", "shade_field", "draw_field",
    "draw_robot", "draw_percepts", "draw_belief",
    "draw_particles", "draw_post_measurement", "draw_line_landmark_geometry",
    "draw_line_local_view", "draw_line_boxes_figure", "draw_line_constraint_region",
    "draw_odometry_figure", "draw_error_traces", "draw_simulator_view", "draw_step_times",
    "draw_traces", "draw_aibo_figure", "draw_area_timeline", "draw_coverage_vs_tolerance",
    "draw_speed_coverage",
    "draw_scaling", "mark_diagram", "is_diagram", "DETECTION_STYLE", "draw_camera_image",
    "draw_image_line", "draw_detections", "draw_ground_image", "draw_distance_traces",
    "draw_corner_residuals", "draw_implicit_residuals", "draw_intercept_deviation",
    "draw_soft_cuts", "draw_interval_hulls",
    "draw_layer_diagram",
]

Array = NDArray[np.float64]

SKY = "#dbe9f6"
GROUND = "#e3f1df"
HORIZON = "#d62728"
GRID = "#2a7f3f"


def ground_grid_polylines(x_range: tuple[float, float] = (0.0, 3000.0),
                          y_range: tuple[float, float] = (-1500.0, 1500.0),
                          spacing: float = 250.0, samples: int = 200) -> list[Array]:
    """Lines of a square grid on the ground z = 0, each sampled as an ``(samples, 3)`` polyline.

    Parameters
    ----------
    x_range : tuple of float, optional
        ``(x0, x1)``, the grid's extent ahead (robot frame, mm).
    y_range : tuple of float, optional
        ``(y0, y1)``, the grid's extent to the left (robot frame, mm).
    spacing : float, optional
        The distance between neighbouring grid lines (mm).
    samples : int, optional
        The number of points sampled along each line.

    Returns
    -------
    polylines : list of numpy.ndarray
        One ``(samples, 3)`` polyline (robot frame, mm) per grid line: first the lines of
        constant x, then those of constant y.
    """
    xs = np.arange(x_range[0], x_range[1] + 1e-9, spacing)
    ys = np.arange(y_range[0], y_range[1] + 1e-9, spacing)
    out = []
    t = np.linspace(0.0, 1.0, samples)
    for x in xs:
        out.append(np.column_stack([np.full(samples, x), y_range[0] + t * (y_range[1] - y_range[0]),
                                    np.zeros(samples)]))
    for y in ys:
        out.append(np.column_stack([x_range[0] + t * (x_range[1] - x_range[0]), np.full(samples, y),
                                    np.zeros(samples)]))
    return out


def project_polyline(cam: Camera, polyline: ArrayLike, min_depth: float = 1.0) -> Array:
    """Pixels of a robot-frame polyline for drawing: pieces behind the camera become gaps.

    The gaps are NaN rows, which matplotlib draws as breaks; this is a drawing aid only.

    Parameters
    ----------
    cam : Camera
        The camera that sees the polyline.
    polyline : array_like, shape (n, 3)
        The polyline's points in the robot frame (mm).
    min_depth : float, optional
        Points at most this far in front of the camera (mm, along its optical axis) become
        gaps.

    Returns
    -------
    px : numpy.ndarray, shape (n, 2)
        The pixels ``(u, v)`` of the points; NaN rows for the points behind the camera and for
        those projected more than 20 image widths or heights away from the image centre.
    """
    p = np.asarray(polyline, dtype=float)
    pc = cam.to_camera(p)
    front = pc[:, 0] > min_depth
    out = np.full((len(p), 2), np.nan)
    if np.any(front):
        out[front] = cam.project(p[front])
    k = cam.intrinsics
    far = (np.abs(out[:, 0] - k.cx) > 20 * k.width) | (np.abs(out[:, 1] - k.cy) > 20 * k.height)
    out[far] = np.nan
    return out


def draw_image_frame(ax: Axes, cam: Camera, *, sky: bool = True) -> None:
    """Set up ``ax`` as the image: pixel axes (u right, v down), sky and ground shaded.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes to set up.
    cam : Camera
        The camera whose image size and horizon line are drawn.
    sky : bool, optional
        Whether to shade the sky above the camera's horizon line (else the whole image is
        shaded as ground).
    """
    k = cam.intrinsics
    ax.set_xlim(0, k.width)
    ax.set_ylim(k.height, 0)
    ax.set_aspect("equal")
    ax.set_xlabel("u (px)")
    ax.set_ylabel("v (px)")
    ax.set_facecolor(GROUND)
    if sky:
        a, b, c = cam.horizon_line()
        uu, vv = np.meshgrid(np.linspace(0, k.width, 3), np.linspace(0, k.height, 3))
        ax.contourf(uu, vv, a * uu + b * vv + c, levels=[0, np.inf], colors=[SKY], zorder=0)


def draw_camera_view(ax: Axes, cam: Camera, *, grid: list[Array] | None = None,
                     pixel: tuple[float, float] | None = None, title: str | None = None) -> None:
    """The camera image of a ground grid with the horizon line, optionally a marked pixel.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes to draw into (set up by :func:`draw_image_frame`).
    cam : Camera
        The camera whose image is drawn.
    grid : list of numpy.ndarray, optional
        The ground polylines, each ``(n, 3)`` (robot frame, mm), to project; by default
        :func:`ground_grid_polylines`.
    pixel : tuple of float, optional
        A pixel ``(u, v)`` to mark with a cross.
    title : str, optional
        The axes' title.
    """
    draw_image_frame(ax, cam)
    for line in grid if grid is not None else ground_grid_polylines():
        px = project_polyline(cam, line)
        ax.plot(px[:, 0], px[:, 1], color=GRID, lw=0.8)
    seg = cam.horizon_segment()
    if seg is not None:
        ax.plot(seg[:, 0], seg[:, 1], color=HORIZON, lw=2, label="horizon line")
        ax.legend(loc="lower right")
    if pixel is not None:
        ax.plot(*pixel, marker="x", color="k", ms=10, mew=2)
    if title:
        ax.set_title(title)


def draw_ground_view(ax: Axes, cam: Camera, *, pixel: tuple[float, float] | None = None,
                     extent: float = 3000.0) -> str:
    """Top view of the ground: robot, camera's field of view on the ground, a pixel's ground point.

    Returns a one-line description of the pixel's ground point (or why there is none).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes to draw into.
    cam : Camera
        The camera whose field of view on the ground is drawn.
    pixel : tuple of float, optional
        A pixel ``(u, v)`` whose ground point is marked.
    extent : float, optional
        How far ahead the view reaches (mm); it spans as much to the sides.

    Returns
    -------
    text : str
        The description of the pixel's ground point (mm); empty without ``pixel``.
    """
    k = cam.intrinsics
    ax.set_aspect("equal")
    ax.set_xlim(-200, extent)
    ax.set_ylim(-extent / 2, extent / 2)
    ax.set_xlabel("x (forward) [mm]")
    ax.set_ylabel("y (left) [mm]")
    ax.grid(alpha=0.3)
    # footprint of the image on the ground: sample the border, keep what is below the horizon
    border = np.concatenate([
        np.column_stack([np.linspace(0, k.width, 60), np.full(60, k.height)]),
        np.column_stack([np.full(60, k.width), np.linspace(k.height, 0, 60)]),
        np.column_stack([np.linspace(k.width, 0, 60), np.zeros(60)]),
        np.column_stack([np.zeros(60), np.linspace(0, k.height, 60)]),
    ])
    pts, below = cam.ground_points(border)
    if len(pts):
        far = np.linalg.norm(pts[:, :2], axis=1) < 20 * extent
        pts = pts[far]
        if len(pts) > 2:
            ax.fill(pts[:, 0], pts[:, 1], color=SKY, alpha=0.7, label="seen ground")
    ax.plot(0, 0, marker=(3, 0, -90), ms=14, color="k", label="robot")
    text = ""
    if pixel is not None:
        try:
            g = cam.ground_point(np.asarray(pixel, dtype=float))
            ax.plot(g[0], g[1], "x", color="k", ms=10, mew=2, label="ground point")
            text = f"pixel ({pixel[0]:.0f}, {pixel[1]:.0f}) -> ground ({g[0]:.0f}, {g[1]:.0f}) mm"
            title = f"ground point ({g[0]:.0f}, {g[1]:.0f}) mm"
        except HorizonError:
            text = f"pixel ({pixel[0]:.0f}, {pixel[1]:.0f}) is on or above the horizon: no ground point"
            title = "above the horizon: no ground point"
        ax.set_title(title)
    ax.legend(loc="upper right")
    return text


def draw_frame_3d(ax: Axes, origin: ArrayLike, rotation: ArrayLike, length: float,
                  names: tuple[str, str, str], colors: tuple[str, str, str] = ("C3", "C2", "C0"),
                  **kw: float) -> None:
    """Three arrows for the axes of a frame (columns of ``rotation``) at ``origin``.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.axes3d.Axes3D
        The 3-D axes to draw into.
    origin : array_like, shape (3,)
        The frame's origin.
    rotation : array_like, shape (3, 3)
        The frame's rotation; its columns are the directions of the frame's axes.
    length : float
        The arrows' length, in the units of ``origin``.
    names : tuple of str
        The labels of the three axes, drawn beyond the arrows' tips.
    colors : tuple of str, optional
        The colours of the three arrows and their labels.
    **kw
        Passed on to ``ax.quiver`` for each arrow.
    """
    o = np.asarray(origin, dtype=float)
    r = np.asarray(rotation, dtype=float)
    for i in range(3):
        d = r[:, i] * length
        ax.quiver(*o, *d, color=colors[i], arrow_length_ratio=0.15, **kw)
        ax.text(*(o + 1.12 * d), names[i], color=colors[i])


def draw_pinhole_model(point: ArrayLike = (1.0, 0.35, 0.25), f: float = 0.45,
                       size: tuple[float, float] = (0.7, 0.5)) -> plt.Figure:
    """Figure 2.2: the image plane with its coordinates (left) and the central projection (right).

    ``point`` is in camera coordinates; its image is computed with (2.1)
    (:func:`worldmodel.vision.camera.pinhole_project`).

    Parameters
    ----------
    point : array_like, shape (3,), optional
        The point p in camera coordinates (the drawing's units, with ``f``).
    f : float, optional
        The focal length: the image plane's distance from the projection centre C.
    size : tuple of float, optional
        ``(width, height)`` of the image plane drawn, in the same units.

    Returns
    -------
    fig : matplotlib.figure.Figure
        A new figure with the two panels.
    """
    p = np.asarray(point, dtype=float)
    p_img = pinhole_project(p, f)
    w, h = size
    # 3.6 in high: a 3-D panel is square, as wide as it is high, and at least 300 px wide
    fig = plt.figure(figsize=(7.0, 3.6))
    grid = fig.add_gridspec(1, 2, width_ratios=[1.0, 1.1])
    ax0 = fig.add_subplot(grid[0, 0])
    # image as seen from behind the camera: camera y (left) -> image left, z up -> image up.
    ax0.add_patch(plt.Rectangle((-w / 2, -h / 2), w, h, fill=False, lw=1.5))
    ax0.annotate("", xy=(-w / 2 + 0.18, h / 2), xytext=(-w / 2, h / 2),
                 arrowprops=dict(arrowstyle="->", lw=1.5))
    ax0.text(-w / 2 + 0.2, h / 2 + 0.02, "$u$ ($x_I$)")
    ax0.annotate("", xy=(-w / 2, h / 2 - 0.18), xytext=(-w / 2, h / 2),
                 arrowprops=dict(arrowstyle="->", lw=1.5))
    ax0.text(-w / 2 - 0.09, h / 2 - 0.22, "$v$ ($y_I$)")
    ax0.plot(0, 0, "o", color="k")
    ax0.text(0.015, -0.05, "$C_I = (c_x, c_y)$")
    ax0.annotate("", xy=(-0.15, 0), xytext=(0, 0), arrowprops=dict(arrowstyle="->", color="C2"))
    ax0.text(-0.16, 0.02, "$y_C$", color="C2")
    ax0.annotate("", xy=(0, 0.15), xytext=(0, 0), arrowprops=dict(arrowstyle="->", color="C0"))
    ax0.text(0.01, 0.15, "$z_C$", color="C0")
    ax0.plot(-p_img[1], p_img[2], "o", color="C1")
    ax0.text(-p_img[1] + 0.015, p_img[2] + 0.015, "$p_I$", color="C1")
    ax0.set_xlim(-w / 2 - 0.12, w / 2 + 0.05)
    ax0.set_ylim(-h / 2 - 0.05, h / 2 + 0.08)
    ax0.set_aspect("equal")
    ax0.axis("off")
    ax0.set_title("image plane, seen from behind")

    ax = fig.add_subplot(grid[0, 1], projection="3d")
    draw_frame_3d(ax, (0, 0, 0), np.eye(3), 0.3, ("$x_C$", "$y_C$", "$z_C$"))
    corners = np.array([[f, w / 2, h / 2], [f, -w / 2, h / 2], [f, -w / 2, -h / 2],
                        [f, w / 2, -h / 2], [f, w / 2, h / 2]])
    ax.plot(*corners.T, color="k", lw=1)
    ax.plot([0, p[0]], [0, p[1]], [0, p[2]], color="C1", ls="--", lw=1)
    ax.scatter(*p, color="C1")
    ax.text(*p, "  $p$", color="C1")
    ax.scatter(*p_img, color="C1")
    ax.text(*p_img, " $p_I$", color="C1")
    ax.scatter(f, 0, 0, color="k")
    ax.text(f, 0, -0.1, "$C_I$")
    ax.scatter(0, 0, 0, color="k")
    ax.text(0, 0, -0.08, "$C$")
    ax.plot([0, f], [0, 0], [0, 0], color="k", lw=0.8)
    ax.text(f / 2, 0, 0.02, "$f$")
    ax.set_xlim(0, 1.05)
    ax.set_ylim(-0.5, 0.5)
    ax.set_zlim(-0.4, 0.4)
    ax.set_box_aspect((1.05, 1.0, 0.8), zoom=1.3)
    ax.view_init(elev=18, azim=-130)
    ax.set_axis_off()
    ax.set_title("central projection at C, (2.1)")
    fig.tight_layout()
    return fig


def draw_frames_and_horizon(cam: Camera, *, axis_length: float = 150.0) -> plt.Figure:
    """Figure 2.3: robot and camera frames with the horizon plane (top), and the image (below).

    Drawn for the book's column: the 3-D panel has at most three ticks per axis, two on y (no
    colliding tick labels, the y label clear of them); the panels are stacked, each over 300 px
    wide (side by side, the square 3-D panel and the image would each be narrower).

    Parameters
    ----------
    cam : Camera
        The camera whose frame, horizon plane and image are drawn.
    axis_length : float, optional
        The length of the camera frame's axis arrows (mm); the robot frame's are 0.6 of it,
        so that the label of z_R stays clear of the camera frame above it.

    Returns
    -------
    fig : matplotlib.figure.Figure
        A new figure with the 3-D panel and the camera image.
    """
    fig = plt.figure(figsize=(6.0, 7.0))
    grid = fig.add_gridspec(2, 1, height_ratios=[1.2, 1.0])
    ax = fig.add_subplot(grid[0, 0], projection="3d")
    o = cam.pose.omega
    # the robot frame's arrows shorter: z_R's label stays below the camera frame's origin
    draw_frame_3d(ax, (0, 0, 0), np.eye(3), 0.6 * axis_length, ("$x_R$", "$y_R$", "$z_R$"))
    draw_frame_3d(ax, o, cam.rotation, axis_length, ("$x_C$", "$y_C$", "$z_C$"))
    ax.plot([0, o[0]], [0, o[1]], [0, o[2]], color="0.5", ls=":")
    # ground grid and horizon plane patch
    s = np.linspace(-100, 700, 5)
    gx, gy = np.meshgrid(s, np.linspace(-300, 300, 5))
    ax.plot_surface(gx, gy, np.zeros_like(gx), color=GROUND, alpha=0.5, edgecolor=GRID, lw=0.3)
    ax.plot_surface(gx, gy, np.full_like(gx, o[2]), color=HORIZON, alpha=0.12, edgecolor="none")
    ax.text(700, 300, o[2] * 1.15, "horizon plane $H$", color=HORIZON)
    # the optical axis down to the ground, and the field of view's central ray
    try:
        g = cam.ground_point(np.array([cam.intrinsics.cx, cam.intrinsics.cy]))
        ax.plot(*np.column_stack([o, g]), color="C1", lw=1.2)
        ax.scatter(*g, color="C1")
    except HorizonError:
        pass
    z_top = max(300.0, o[2] * 1.4)
    ax.set_xlim(-100, 700)
    ax.set_ylim(-300, 300)
    ax.set_zlim(0, z_top)
    ax.set_box_aspect((800, 600, z_top), zoom=1.1)
    ax.view_init(elev=16, azim=-120)
    # three ticks an axis (two on y), off the box's corners: at the column's width more collide
    ax.set_xticks([0, 300, 600])
    ax.set_yticks([-200, 200])
    step = 50 * math.floor(z_top / 100)
    ax.set_zticks([0, step, 2 * step])
    ax.tick_params(pad=0)
    ax.set_xlabel("x (mm)", labelpad=2)
    ax.set_ylabel("y (mm)", labelpad=6)
    ax.set_zlabel("z (mm)", labelpad=-2)
    ax.set_title("frames R and C, horizon plane")
    ax2 = fig.add_subplot(grid[1, 0])
    draw_camera_view(ax2, cam, title="camera image")
    fig.tight_layout()
    return fig


def camera_explorer_figure(cam: Camera, pixel: tuple[float, float], *,
                           fig: plt.Figure | None = None) -> plt.Figure:
    """The explorer of §2.1: the image of a ground grid and horizon, and a pixel's ground point.

    Draws into ``fig`` when given (e.g. by :func:`explorer`), else into a new 5.5 x 7.4 in
    figure; the two panels are stacked, each over 300 px wide in the book's column.

    Parameters
    ----------
    cam : Camera
        The camera whose image and ground view are drawn.
    pixel : tuple of float
        The pixel ``(u, v)`` marked in the image and projected onto the ground.
    fig : matplotlib.figure.Figure, optional
        The (empty) figure to draw into.

    Returns
    -------
    fig : matplotlib.figure.Figure
        ``fig`` or the new figure, with the camera image (top) and the ground view (below).
    """
    if fig is None:
        fig = plt.figure(figsize=(5.5, 7.4))
    ax0, ax1 = fig.subplots(2, 1, gridspec_kw={"height_ratios": [0.85, 1.0]})
    draw_camera_view(ax0, cam, pixel=pixel,
                     title=(f"h = {cam.pose.height:.0f} mm, tilt {math.degrees(cam.pose.tilt):.0f}°, "
                            f"roll {math.degrees(cam.pose.roll):.0f}°"))
    draw_ground_view(ax1, cam, pixel=pixel)
    fig.tight_layout()
    return fig


# --------------------------------------------------------------------------- §2.2 diagrams


def _side_view_axes(ax: Axes, xmax: float, zmax: float) -> None:
    ax.set_aspect("equal")
    ax.axhline(0, color="0.3", lw=1.5)
    ax.set_xlim(-0.08 * xmax, xmax)
    ax.set_ylim(-0.18 * zmax, zmax)
    ax.set_xlabel("x (forward) [mm]")
    ax.set_ylabel("z (up) [mm]")


def _ray(ax: Axes, origin: ArrayLike, angle: float, length: float, **kw) -> None:
    """A ray in the x-z plane at ``angle`` below the horizontal (positive = down)."""
    o = np.asarray(origin, dtype=float)
    ax.plot([o[0], o[0] + length * math.cos(angle)], [o[1], o[1] - length * math.sin(angle)], **kw)


def _arc(ax: Axes, centre: ArrayLike, radius: float, a0: float, a1: float, label: str = "",
         **kw) -> None:
    """An angle arc between two directions given as mathematical angles (rad, CCW from +x)."""
    c = np.asarray(centre, dtype=float)
    t = np.linspace(a0, a1, 50)
    ax.plot(c[0] + radius * np.cos(t), c[1] + radius * np.sin(t), lw=1, **kw)
    if label:
        m = (a0 + a1) / 2
        ax.text(c[0] + 1.25 * radius * math.cos(m), c[1] + 1.25 * radius * math.sin(m), label,
                ha="center", va="center", **{k: v for k, v in kw.items() if k == "color"})


def draw_ball_geometry(cam: Camera, ball_distance: float, rho: float) -> plt.Figure:
    """Figure 2.4: the tilt and the ball as reference object, from a camera and a ball.

    Top: side view with the tilt beta, the vertical angle gamma of the ball centre in the
    image (measured by projecting it with ``cam``), the bearing angle pi/2 - beta + gamma to
    the vertical, d and q. Bottom: the ball's angular radius alpha, sin(alpha) = rho/q (2.17).

    Parameters
    ----------
    cam : Camera
        The camera (its height h and tilt beta) that sees the ball.
    ball_distance : float
        The ball's distance d ahead of the robot on the ground (mm).
    rho : float
        The ball's radius (mm).

    Returns
    -------
    fig : matplotlib.figure.Figure
        A new figure with the side view and the angular radius.
    """
    h = cam.pose.height
    beta = cam.pose.tilt
    centre = np.array([ball_distance, 0.0, rho])
    k = cam.intrinsics
    _, v = cam.project(centre)
    gamma = math.atan((k.cy - v) / k.fy)                 # above the optical axis, as measured
    q = float(np.linalg.norm(centre - cam.pose.omega))
    alpha = math.asin(rho / q)
    # stacked: side by side, the angular radius would be under 300 px wide in the site's
    # 700 px column (issue 23)
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(6.0, 6.2),
                                  gridspec_kw={"height_ratios": [1.15, 1.0]})
    _side_view_axes(ax, 1.1 * ball_distance, 2.2 * h)
    c = np.array([0.0, h])
    ax.plot(*c, "ko")
    ax.text(-0.05 * ball_distance, h, "C", ha="right")
    ax.plot([0, 0], [0, h], color="0.5", ls=":")
    ax.text(0.01 * ball_distance, h / 2, "h", color="0.3")
    _ray(ax, c, 0.0, 0.5 * ball_distance, color="0.6", ls="--")               # horizontal
    _ray(ax, c, beta, 1.05 * ball_distance, color="C0", lw=1.5)               # optical axis
    _ray(ax, c, beta - gamma, q, color="C1", lw=1.2)                          # ray to the ball
    ax.add_patch(plt.Circle((ball_distance, rho), rho, color="C1", alpha=0.6))
    r = 0.32 * ball_distance
    _arc(ax, c, r, -beta, 0.0, "β", color="C0")
    _arc(ax, c, 0.8 * r, -beta, -(beta - gamma), "γ", color="C1")
    _arc(ax, c, 0.18 * ball_distance, -math.pi / 2, -(beta - gamma), "π/2−β+γ", color="C2")
    ax.annotate("", xy=(ball_distance, -0.08 * h), xytext=(0, -0.08 * h),
                arrowprops=dict(arrowstyle="<->", color="0.3"))
    ax.annotate("d", (ball_distance / 2, -0.08 * h), textcoords="offset points", xytext=(0, -1),
                ha="center", va="top")
    ax.text(0.55 * ball_distance, h - 0.55 * (h - rho) + 0.05 * h, "q", color="C1")
    ax.set_title(f"tilt β = {math.degrees(beta):.0f}°, γ = {math.degrees(gamma):.1f}°")
    # bottom: angular radius
    ax2.set_aspect("equal")
    ax2.axis("off")
    ax2.plot(0, 0, "ko")
    ax2.text(-0.03, 0, "C", ha="right", va="center")
    ax2.add_patch(plt.Circle((1.0, 0.0), math.sin(alpha) * 4, color="C1", alpha=0.6))
    a_draw = math.asin(min(0.9, 4 * math.sin(alpha)))            # exaggerated for legibility
    rr = 4 * math.sin(alpha)
    for s in (1, -1):
        t = (math.cos(a_draw), s * math.sin(a_draw))
        ax2.plot([0, t[0] * math.cos(a_draw)], [0, t[1] * math.cos(a_draw)], color="C1")
    ax2.plot([0, 1], [0, 0], color="0.4", ls="--")
    ax2.plot([1, 1 - rr * math.sin(a_draw)], [0, rr * math.cos(a_draw)], color="k", lw=1)
    ax2.text(1.02, 0.5 * rr, "ρ")
    ax2.text(0.5, -0.08, "q", ha="center")
    _arc(ax2, (0, 0), 0.3, 0, a_draw, "α", color="k")
    ax2.set_xlim(-0.15, 1.4)
    ax2.set_ylim(-0.45, 0.45)
    ax2.set_title(f"angular radius α = {math.degrees(alpha):.2f}°\n(drawn enlarged)")
    fig.tight_layout()
    return fig


def draw_landmark_geometry(cam: Camera, distance: float, landmark_height: float) -> plt.Figure:
    """Figure 2.8: tilt beta, landmark of height h_R, the image angles gamma (top) and delta (foot).

    The angles are measured as the camera sees them: the landmark's top and foot are projected
    with ``cam`` and converted to angles above/below the optical axis.

    Parameters
    ----------
    cam : Camera
        The camera (its height h and tilt beta) that sees the landmark.
    distance : float
        The landmark's distance d ahead of the robot (mm).
    landmark_height : float
        The landmark's height h_R (mm).

    Returns
    -------
    fig : matplotlib.figure.Figure
        A new figure with the side view.
    """
    h, beta = cam.pose.height, cam.pose.tilt
    k = cam.intrinsics
    top = np.array([distance, 0.0, landmark_height])
    foot = np.array([distance, 0.0, 0.0])
    gamma = math.atan((k.cy - cam.project(top)[1]) / k.fy)
    delta = math.atan((cam.project(foot)[1] - k.cy) / k.fy)
    fig, ax = plt.subplots(figsize=(7.0, 3.6))
    _side_view_axes(ax, 1.15 * distance, 1.35 * landmark_height)
    c = np.array([0.0, h])
    ax.plot(*c, "ko")
    ax.text(-0.03 * distance, h, "C", ha="right")
    ax.plot([distance, distance], [0, landmark_height], color="C3", lw=6, solid_capstyle="butt")
    ax.text(distance * 1.02, landmark_height / 2, "$h_R$", color="C3")
    ax.plot([0, 0], [0, h], color="0.5", ls=":")
    ax.text(0.01 * distance, h / 2, "h", color="0.3")
    _ray(ax, c, 0.0, 1.1 * distance, color=HORIZON, ls="--", lw=1)
    ax.text(1.1 * distance, h, " horizon", color=HORIZON, va="center")
    _ray(ax, c, beta, 1.05 * distance, color="C0", lw=1.5)
    ax.text(1.05 * distance * math.cos(beta), h - 1.05 * distance * math.sin(beta), " optical axis",
            color="C0", va="center")
    ax.plot([0, distance], [h, landmark_height], color="C1")
    ax.plot([0, distance], [h, 0], color="C1")
    r = 0.35 * distance
    _arc(ax, c, r, -beta, 0.0, "β", color="C0")
    _arc(ax, c, 0.55 * r, -beta, math.atan2(landmark_height - h, distance), "γ", color="C1")
    _arc(ax, c, 0.8 * r, -math.atan2(h, distance), -beta, "δ", color="C2")
    ax.annotate("", xy=(distance, -0.06 * landmark_height), xytext=(0, -0.06 * landmark_height),
                arrowprops=dict(arrowstyle="<->", color="0.3"))
    ax.annotate("d", (distance / 2, -0.06 * landmark_height), textcoords="offset points",
                xytext=(0, -1), ha="center", va="top")
    ax.set_title(f"β = {math.degrees(beta):.0f}°: γ = {math.degrees(gamma):.1f}° above, "
                 f"δ = {math.degrees(delta):.1f}° below the image centre")
    fig.tight_layout()
    return fig


def draw_corner_geometry(cam: Camera, corner: ArrayLike, directions: ArrayLike,
                         length: float = 250.0, wrong_tilt: float | None = None) -> plt.Figure:
    """Figure 2.5: a field-line corner and its image; point numbering; the decomposition of v.

    ``corner`` is the corner point on the ground (mm), ``directions`` the two leg directions
    (radians, CCW from the robot's x axis). Top: the image with the points projected by
    ``cam``. Middle: the corner on the ground with the bisector; p2 lies counter-clockwise
    of it. Bottom: v decomposed into b along w and a along Rz(pi/2) w, (2.23)-(2.25), for the
    image points projected back onto the ground with the tilt ``wrong_tilt`` (default: the
    camera's own tilt + 5 degrees), so that the projected corner is no longer right-angled;
    beside it, its numbers. Three rows: side by side, the panels would be under 300 px wide in
    the book's column.

    Parameters
    ----------
    cam : Camera
        The camera that sees the corner.
    corner : array_like, shape (2,)
        The corner point ``(x, y)`` on the ground (robot frame, mm).
    directions : array_like, shape (2,)
        The directions of the two legs (rad, CCW from the robot's x axis).
    length : float, optional
        The length of each leg (mm).
    wrong_tilt : float, optional
        The tilt (rad) with which the image points are projected back onto the ground; by
        default the camera's tilt + 5 degrees.

    Returns
    -------
    fig : matplotlib.figure.Figure
        A new figure with the image, the ground view, the decomposition and its numbers.
    """
    p1 = np.array([*np.asarray(corner, dtype=float), 0.0])
    d = np.asarray(directions, dtype=float)
    bis = math.atan2(np.sin(d).sum(), np.cos(d).sum())
    ends = [p1 + length * np.array([math.cos(a), math.sin(a), 0.0]) for a in d]
    # p2: the end counter-clockwise of the bisector
    ccw = [math.sin(a - bis) > 0 for a in d]
    p2, p3 = (ends[0], ends[1]) if ccw[0] else (ends[1], ends[0])
    fig = plt.figure(figsize=(7.0, 10.0))
    grid = fig.add_gridspec(3, 1, height_ratios=[1.05, 0.75, 1.35])
    ax0 = fig.add_subplot(grid[0])
    draw_image_frame(ax0, cam)
    for e in (p2, p3):
        seg = np.array([cam.project(p1 + t * (e - p1)) for t in np.linspace(0, 1, 30)])
        ax0.plot(seg[:, 0], seg[:, 1], color="0.25", lw=3)
    for p, name in ((p1, "$p_1$"), (p2, "$p_2$"), (p3, "$p_3$")):
        u, v = cam.project(p)
        ax0.plot(u, v, "o", color="k")
        ax0.annotate(name, (u, v), textcoords="offset points", xytext=(0, 6), ha="center",
                     va="bottom")
    ax0.set_title("the corner in the image")
    ax1 = fig.add_subplot(grid[1])
    ax1.set_aspect("equal")
    for e in (p2, p3):
        ax1.plot([p1[0], e[0]], [p1[1], e[1]], color="0.2", lw=3)
    b_end = p1[:2] + 1.1 * length * np.array([math.cos(bis), math.sin(bis)])
    ax1.plot([p1[0], b_end[0]], [p1[1], b_end[1]], "k:", label="bisector")
    for p, name in ((p1, "$P_1$"), (p2, "$P_2$"), (p3, "$P_3$")):
        ax1.plot(p[0], p[1], "o", color="k")
        ax1.annotate(name, (p[0], p[1]), textcoords="offset points", xytext=(6, 0),
                     va="center")
    ax1.plot(0, 0, marker=(3, 0, -90), ms=12, color="k")
    ax1.annotate("robot", (0, 0), textcoords="offset points", xytext=(0, -10), ha="center",
                 va="top")
    pts = np.array([[0.0, 0.0], p1[:2], p2[:2], p3[:2]])
    pad = 0.18 * np.ptp(pts[:, 0])
    ax1.set_xlim(pts[:, 0].min() - pad, pts[:, 0].max() + 1.6 * pad)
    ax1.set_ylim(pts[:, 1].min() - 1.2 * pad, pts[:, 1].max() + 0.6 * pad)
    ax1.xaxis.set_major_locator(plt.MaxNLocator(4))
    ax1.set_xlabel("x (mm)")
    ax1.set_ylabel("y (mm)")
    ax1.legend(loc="upper left")
    ax1.set_title("on the ground: $P_2$ is\ncounter-clockwise of the bisector")
    ax2 = fig.add_subplot(grid[2])
    ax2.set_aspect("equal")
    ax2.set_anchor("W")
    wrong = cam.with_pose(tilt=cam.pose.tilt + math.radians(5) if wrong_tilt is None else wrong_tilt)
    q1, q2, q3 = wrong.ground_point(cam.project(np.array([p1, p2, p3])))
    vv, ww = (q2 - q1)[:2], (q3 - q1)[:2]
    nw = np.array([-ww[1], ww[0]])
    b = vv @ ww / np.linalg.norm(ww)
    a = vv @ nw / np.linalg.norm(ww)
    o = np.zeros(2)
    bw = b * ww / np.linalg.norm(ww)
    corners = np.array([o, vv, ww, bw])
    centre = corners.mean(axis=0)

    def vector(start, end, name, colour, **kw):
        ax2.annotate("", xy=end, xytext=start, arrowprops=dict(arrowstyle="->", color=colour, **kw))
        # the name beside the middle of the arrow, on the side away from the drawing's centre
        mid = (np.asarray(start) + np.asarray(end)) / 2
        d = np.asarray(end) - np.asarray(start)
        n = np.array([-d[1], d[0]]) / max(float(np.linalg.norm(d)), 1e-12)
        if n @ (mid - centre) < 0:
            n = -n
        ax2.annotate(name, mid, textcoords="offset points", xytext=tuple(12 * n), color=colour,
                     ha="center", va="center", fontsize="large")

    vector(o, vv, "$v$", "C0", lw=2)
    vector(o, ww, "$w$", "C1", lw=2)
    vector(o, bw, "$b$", "C2", lw=1.5, ls="--")
    vector(bw, vv, "$a$", "C3", lw=1.5, ls="--")
    ax2.plot(*o, "ko")
    away = -centre / max(float(np.linalg.norm(centre)), 1e-12)     # P1's name off the arrows
    ax2.annotate("$P_1$", (0, 0), textcoords="offset points", xytext=tuple(12 * away),
                 ha="center", va="center")
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    half = 0.65 * float(np.max(hi - lo))        # a square panel, wide enough for the column
    mid = (lo + hi) / 2
    ax2.set_xlim(mid[0] - half, mid[0] + half)
    ax2.set_ylim(mid[1] - half, mid[1] + half)
    ax2.grid(alpha=0.3)
    ax2.set_xlabel("x from $P_1$ (mm)")
    ax2.set_ylabel("y from $P_1$ (mm)")
    ax2.set_title("v decomposed along w")
    phi = math.degrees(math.pi - math.atan2(a, b))
    # the numbers beside the panel, outside it (tight_layout leaves room for them)
    ax2.text(1.06, 1.0,
             f"projected back with tilt {math.degrees(wrong.pose.tilt):.0f}°\n"
             f"instead of {math.degrees(cam.pose.tilt):.0f}°:\n\n"
             "$v = b\\,w/|w| + a\\,R_z(\\pi/2)\\,w/|w|$ (2.25)\n\n"
             f"b = {b:.0f} mm (2.23)\na = {a:.0f} mm (2.24)\n\n".replace("-", "−")
             + f"φ = π − atan2(a, b) = {phi:.1f}° (2.26)",
             transform=ax2.transAxes, va="top", ha="left", linespacing=1.5)
    fig.tight_layout(h_pad=0.5)
    return fig


def draw_neck_geometry(phi: float, H: float, l1: float, l2: float, theta: float) -> plt.Figure:
    """Figure 2.10: the Aibo's neck joint and the camera height, placed by (2.38)/(2.39).

    The neck joint N sits at height H; the first link l1 leaves it at the joint angle phi
    (from the vertical), the second link l2 reaches the camera C, whose height is
    h(phi) = H + l1 cos(phi) - l2 sin(pi/2 - theta - phi) (2.38) and whose tilt is
    beta = pi - theta + phi (2.39).

    Parameters
    ----------
    phi : float
        The neck's joint angle phi (rad, from the vertical).
    H : float
        The height of the neck joint N above the ground (mm).
    l1, l2 : float
        The lengths of the first and the second link (mm).
    theta : float
        The fixed angle theta of the head in (2.38) and (2.39) (rad).

    Returns
    -------
    fig : matplotlib.figure.Figure
        A new figure with the side view.
    """
    # (2.38) fixes the heights only; horizontally the links are placed so that the head is in
    # front of the neck, as on the robot
    n = np.array([0.0, H])
    a = n + l1 * np.array([-math.sin(phi), math.cos(phi)])
    u = np.array([math.sin(theta + phi), -math.cos(theta + phi)])
    c = a + l2 * u
    h = H + l1 * math.cos(phi) - l2 * math.sin(math.pi / 2 - theta - phi)
    beta = math.pi - theta + phi
    assert abs(c[1] - h) < 1e-9
    fig, ax = plt.subplots(figsize=(7, 4.5))
    span = 2.6 * (l1 + l2)
    _side_view_axes(ax, span, H + 1.6 * (l1 + l2))
    ax.set_xlim(-span / 3, span)
    ax.plot([n[0], n[0]], [0, n[1]], color="0.4", lw=4, label="body / neck")
    ax.plot([n[0], a[0], c[0]], [n[1], a[1], c[1]], color="k", lw=2.5)
    ax.plot(*n, "o", color="C0", ms=9)
    ax.text(n[0] - 8, n[1], "N", ha="right", color="C0")
    down = np.array([a[1] - n[1], n[0] - a[0]]) / l1           # the normal below the link l1
    ax.annotate("$l_1$", (n + a) / 2, textcoords="offset points", xytext=tuple(9 * down),
                ha="center", va="center")
    ax.text(*((a + c) / 2 + [5, 0]), "$l_2$")
    ax.plot(*c, "o", color="C1", ms=9)
    ax.text(c[0] + 6, c[1] + 6, "C", color="C1")
    _ray(ax, c, beta, 0.9 * span, color="C1", ls="--")
    _ray(ax, c, 0.0, 0.45 * span, color="0.6", ls=":")
    _arc(ax, c, 0.25 * span, -beta, 0.0, "β", color="C1")
    l1_dir = math.atan2(math.cos(phi), -math.sin(phi))
    _arc(ax, n, 0.35 * l1, min(l1_dir, math.pi / 2), max(l1_dir, math.pi / 2), "φ", color="C0")
    ax.plot([n[0], n[0]], [n[1], n[1] + 1.2 * l1], color="C0", ls=":", lw=1)
    ax.annotate("", xy=(-span / 3 + 10, H), xytext=(-span / 3 + 10, 0),
                arrowprops=dict(arrowstyle="<->", color="0.3"))
    ax.text(-span / 3 + 14, H / 2, "H")
    ax.annotate("", xy=(c[0], h), xytext=(c[0], 0), arrowprops=dict(arrowstyle="<->", color="C1"))
    ax.annotate("h(φ)", (c[0], h / 2), textcoords="offset points", xytext=(4, 0), color="C1",
                va="center")
    ax.set_title(f"φ = {math.degrees(phi):.0f}°, θ = {math.degrees(theta):.0f}°: "
                 f"h = {h:.1f} mm, β = {math.degrees(beta):.0f}°")
    fig.tight_layout()
    return fig


# --------------------------------------------------------------------------- §2.2-2.3 curves


def draw_corner_residuals(fig: plt.Figure, tilts: ArrayLike, cosine: ArrayLike,
                          oriented: ArrayLike, *, true_tilt_deg: float, distance: float,
                          height: float = 150.0) -> plt.Figure:
    r"""Figure 2.6: the two residuals of a projected corner as functions of the camera tilt.

    Top, the unoriented residual :math:`\cos\varphi(\beta)` (2.21); below, the oriented
    residual :math:`\pi/2 - \mathrm{atan2}(a, b)` (2.27); both with the true tilt marked.
    NaN values are drawn as gaps. The panels are stacked and share the tilt axis (side by
    side, each would be under 300 px wide in the book's column).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The (empty) figure to draw into, e.g. the one :func:`worldmodel.book.explorer` passes.
    tilts : array_like, shape (n,)
        The tilts :math:`\beta` (rad) at which the residuals are evaluated; drawn in degrees.
    cosine : array_like, shape (n,)
        :math:`\cos\varphi(\beta)` at each tilt (NaN where it is undefined).
    oriented : array_like, shape (n,)
        The oriented residual (rad) at each tilt (NaN where a point has no ground point);
        drawn in degrees.
    true_tilt_deg : float
        The camera's true tilt (degrees), marked by a dotted vertical line.
    distance : float
        How far ahead the corner lies (mm), for the title.
    height : float, optional
        The camera's height above the ground (mm), for the title.

    Returns
    -------
    matplotlib.figure.Figure
        ``fig``, with two axes.
    """
    ax0, ax1 = fig.subplots(2, 1, sharex=True)
    for ax, y, title, ylabel in (
            (ax0, cosine, "unoriented (2.21)", r"$\cos\varphi(\beta)$ [–]"),
            (ax1, np.degrees(oriented), "oriented (2.27)",
             r"$\pi/2 - \mathrm{atan2}(a, b)$ [°]")):
        ax.plot(np.degrees(tilts), y)
        ax.axhline(0, color="k", lw=0.8)
        ax.axvline(true_tilt_deg, color="C3", ls=":", label=f"true tilt {true_tilt_deg:.0f}°")
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.legend(loc="best")
    ax1.set_xlabel("tilt β [°]")
    fig.suptitle(f"corner {distance:.0f} mm ahead, camera {height:.0f} mm high")
    fig.tight_layout()
    return fig


def draw_implicit_residuals(fig: plt.Figure, tilts: ArrayLike, f_values: ArrayLike,
                            g_values: ArrayLike, f_roots: Sequence[float],
                            g_roots: Sequence[float], *, true_tilt_deg: float, distance: float,
                            landmark_height: float, height: float) -> plt.Figure:
    r"""Figure 2.9: the residuals f (2.36) and g (2.37) of the implicit tilt, with their roots.

    The tilt from a landmark is a root of :math:`f(\beta)` or :math:`g(\beta)`, drawn one
    above the other on a shared tilt axis (side by side, each panel would be under 300 px wide
    in the book's column). The lower panel's vertical range is cut at the 75th percentile of
    :math:`g`, which grows steeply towards the poles of tan; the roots are marked on the zero
    line.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The (empty) figure to draw into, e.g. the one :func:`worldmodel.book.explorer` passes.
    tilts : array_like, shape (n,)
        The tilts :math:`\beta` (rad) at which the residuals are evaluated; drawn in degrees.
    f_values : array_like, shape (n,)
        :math:`f(\beta)` (rad²), NaN outside its domain.
    g_values : array_like, shape (n,)
        :math:`g(\beta)` (mm²).
    f_roots, g_roots : sequence of float
        The roots (rad) of the expressions squared in :math:`f` and :math:`g`.
    true_tilt_deg : float
        The camera's true tilt (degrees), marked by a dotted vertical line.
    distance, landmark_height, height : float
        The landmark's distance d, its height :math:`h_R` and the camera's height h (mm), for
        the title.

    Returns
    -------
    matplotlib.figure.Figure
        ``fig``, with two axes.
    """
    ax0, ax1 = fig.subplots(2, 1, sharex=True)
    ax0.plot(np.degrees(tilts), f_values)
    ax1.plot(np.degrees(tilts), g_values)
    for ax, name, ylabel in ((ax0, "f (2.36)", "f(β) [rad²]"), (ax1, "g (2.37)", "g(β) [mm²]")):
        ax.axvline(true_tilt_deg, color="C3", ls=":", label=f"true tilt {true_tilt_deg:.0f}°")
        ax.set_ylabel(ylabel)
        ax.set_title(name)
        ax.legend()
    ax1.set_xlabel("tilt β [°]")
    ax1.set_ylim(0, float(np.nanpercentile(g_values, 75)))
    for ax, roots in ((ax0, f_roots), (ax1, g_roots)):
        for r in roots:
            ax.plot(np.degrees(r), 0, "o", color="C3", ms=6, clip_on=False)
    fig.suptitle(f"d = {distance:.0f} mm, $h_R$ = {landmark_height:.0f} mm, "
                 f"h = {height:.0f} mm")
    fig.tight_layout()
    return fig


def draw_intercept_deviation(fig: plt.Figure, tilts: ArrayLike, deviation: ArrayLike,
                             visible: tuple[float, float], distances: ArrayLike,
                             max_deviation: ArrayLike, max_deviation_printed: ArrayLike, *,
                             distance: float, height: float, landmark_height: float,
                             fov_deg: float) -> plt.Figure:
    r"""Figure 2.12: the deviation of the intercept method's tilt from the true tilt.

    Top: :math:`|\beta^* - \beta(\beta^*)|` (2.45) over the true tilt :math:`\beta^*` at one
    distance, the tilts at which the whole landmark is in view (2.46) shaded. Bottom: the
    largest deviation in view against the distance, for the derived and for the printed
    (symmetric) range of (2.46), with the thesis' bound of 0.5°.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The (empty) figure to draw into, e.g. the one :func:`worldmodel.book.explorer` passes.
    tilts : array_like, shape (n,)
        The true tilts :math:`\beta^*` (rad) of the top panel; drawn in degrees.
    deviation : array_like, shape (n,)
        The deviation (rad) at each tilt; drawn in degrees.
    visible : (float, float)
        The lowest and highest tilt (rad) at which the landmark is fully in view.
    distances : array_like, shape (m,)
        The distances d (mm) of the bottom panel.
    max_deviation, max_deviation_printed : array_like, shape (m,)
        The largest deviation in view (rad) at each distance, with the derived and with the
        printed tilt range; drawn in degrees.
    distance : float
        The top panel's distance d (mm), also marked in the bottom panel.
    height, landmark_height : float
        The camera's height h and the landmark's height H (mm), for the title.
    fov_deg : float
        The camera's vertical opening angle (degrees), for the title.

    Returns
    -------
    matplotlib.figure.Figure
        ``fig``, with two axes.
    """
    ax0, ax1 = fig.subplots(2, 1)
    ax0.plot(np.degrees(tilts), np.degrees(deviation), label="|β* − β(β*)| (2.45)")
    ax0.axvspan(math.degrees(visible[0]), math.degrees(visible[1]), color="C2", alpha=0.15,
                label="landmark fully in view (2.46, derived)")
    ax0.set_xlabel("true tilt β* [°]")
    ax0.set_ylabel("deviation [°]")
    ax0.set_title(f"d = {distance:.0f} mm, H = {landmark_height:.0f} mm, h = {height:.0f} mm, "
                  f"FOV {fov_deg:.0f}°")
    ax0.legend(loc="upper center")
    ax1.plot(distances, np.degrees(max_deviation), label="visible range (2.46) derived")
    ax1.plot(distances, np.degrees(max_deviation_printed), ls="--",
             label="symmetric range, (2.46) as printed")
    ax1.axhline(0.5, color="C3", ls=":", label="0.5° (thesis' bound)")
    ax1.axvline(distance, color="0.5", lw=0.8)
    ax1.set_xlabel("distance d [mm]")
    ax1.set_ylabel("largest deviation in view [°]")
    ax1.legend(loc="center right")
    fig.tight_layout()
    return fig


# --------------------------------------------------------------------------- diagrams

def mark_diagram(ax: Axes) -> Axes:
    """Mark ``ax`` as a drawing whose axes carry no quantity.

    E.g. a sketch with tick marks for orientation: :func:`readability` then does not ask its
    axes for labels and units. Its text must still be large enough. An axes drawn with
    ``ax.set_axis_off()`` needs no mark.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes to mark.

    Returns
    -------
    ax : matplotlib.axes.Axes
        ``ax``, marked.
    """
    ax._worldmodel_diagram = True
    return ax


def is_diagram(ax: Axes) -> bool:
    """True if ``ax`` was marked with :func:`mark_diagram`.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes to ask.

    Returns
    -------
    bool
        Whether ``ax`` is marked as a diagram.
    """
    return bool(getattr(ax, "_worldmodel_diagram", False))



# --------------------------------------------------------------------------- chapter 2.4

#: how the detections are drawn on a camera image (:func:`draw_detections`)
DETECTION_STYLE = {
    "ball": dict(color="#00e5ff", lw=1.6),
    "line": dict(color="#d62728", lw=1.4),
    "corner": dict(color="#ff00ff", mfc="none", mew=1.8, ms=11, marker="o", ls="none"),
    "post": dict(color="#ffd700", lw=1.6),
    "robot": dict(color="#ff3030", mew=2.2, ms=11, marker="x", ls="none"),
    "mark": dict(color="white", mec="k", ms=8, marker="D", ls="none"),
}


def draw_camera_image(ax: Axes, image: ArrayLike, *, title: str | None = None) -> None:
    """A camera image in its pixel coordinates, without axes.

    The image (RGB ``(h, w, 3)``) is drawn with ``u`` right, ``v`` down, spanning
    ``[0, w] x [0, h]`` (the camera module's convention).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes to draw into.
    image : array_like, shape (h, w, 3)
        The RGB image.
    title : str, optional
        The axes' title.
    """
    img = np.asarray(image)
    h, w = img.shape[:2]
    ax.imshow(img, extent=(0, w, h, 0), interpolation="nearest")
    ax.set_xlim(0, w)
    ax.set_ylim(h, 0)
    ax.set_axis_off()
    if title:
        ax.set_title(title)


def draw_image_line(ax: Axes, line: ArrayLike, width: float, height: float, **kw):
    """The image line ``a u + b v + c = 0`` across a ``width`` x ``height`` image (a horizon).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes to draw into.
    line : array_like, shape (3,)
        The line's coefficients ``(a, b, c)``.
    width, height : float
        The image's size (px).
    **kw
        Passed on to ``ax.plot`` (the line's style).

    Returns
    -------
    line : matplotlib.lines.Line2D or None
        The line drawn, or None if it does not cross the image.
    """
    a, b, c = (float(x) for x in line)
    pts = []
    if abs(b) > 1e-12:
        pts += [(u, -(a * u + c) / b) for u in (0.0, width)]
    if abs(a) > 1e-12:
        pts += [(-(b * w + c) / a, w) for w in (0.0, height)]
    pts = [p for p in pts if -1e-6 <= p[0] <= width + 1e-6 and -1e-6 <= p[1] <= height + 1e-6]
    if len(pts) >= 2:
        pts.sort()
        return ax.plot([pts[0][0], pts[-1][0]], [pts[0][1], pts[-1][1]], **kw)[0]
    return None


def draw_detections(ax: Axes, *, ball=None, lines=(), corners=(), posts=(), robot=None,
                    marks=None) -> None:
    """Draw what :mod:`worldmodel.vision.detection` found onto an image.

    The image is drawn by :func:`draw_camera_image`: the ball's fitted ellipse, the lines'
    centrelines, the corners, the posts' axes from foot to top, the robot's foot point and
    horizon ``marks`` ``(n, 2)`` (see :data:`DETECTION_STYLE`).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes with the camera image.
    ball : BallDetection, optional
        The ball found, drawn as its fitted ellipse.
    lines : sequence of DetectedLine, optional
        The lines found, drawn as their centrelines.
    corners : sequence of DetectedCorner, optional
        The corners found, drawn as circles.
    posts : sequence of PostDetection, optional
        The posts found, drawn as their axes from foot to top.
    robot : RobotDetection, optional
        The robot found, drawn as its foot point.
    marks : array_like, shape (n, 2), optional
        Horizon points (px) to mark.
    """
    from matplotlib.patches import Ellipse

    st = DETECTION_STYLE
    if ball is not None:
        ax.add_patch(Ellipse(ball.centre, 2 * ball.axes[0], 2 * ball.axes[1],
                             angle=math.degrees(ball.angle), fill=False, **st["ball"]))
    for ln in lines:
        e = np.asarray(ln.endpoints)
        ax.plot(e[:, 0], e[:, 1], **st["line"])
    for c in corners:
        ax.plot(*c.point, **st["corner"])
    for p in posts:
        ax.plot([p.foot[0], p.top[0]], [p.foot[1], p.top[1]], **st["post"])
        ax.plot(*p.top, marker="v", color=st["post"]["color"], mec="k", ms=7)
        ax.plot(*p.foot, marker="^", color=st["post"]["color"], mec="k", ms=7)
    if robot is not None:
        ax.plot(*robot.foot, **st["robot"])
    if marks is not None:
        m = np.asarray(marks, float).reshape(-1, 2)
        ax.plot(m[:, 0], m[:, 1], **st["mark"])


def draw_ground_image(ax: Axes, ground: ArrayLike, x_range: tuple[float, float],
                      y_range: tuple[float, float], *, segments=(), points=None,
                      title: str | None = None) -> None:
    """An image projected onto the ground seen from above: ahead up, left to the left.

    The image is :func:`worldmodel.vision.detection.ground_image`'s; ``segments``
    ``(n, 2, 2)`` (robot frame, mm) are drawn dashed over it (the true lines), ``points``
    ``(n, 2)`` as dots.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes to draw into.
    ground : array_like, shape (nx, ny, 3)
        The image of the ground (row 0 farthest ahead, column 0 farthest left).
    x_range : tuple of float
        ``(x0, x1)``, the image's extent ahead (robot frame, mm).
    y_range : tuple of float
        ``(y0, y1)``, the image's extent to the left (robot frame, mm).
    segments : sequence of array_like, optional
        Segments ``(2, 2)`` (robot frame, mm) drawn dashed.
    points : array_like, shape (n, 2), optional
        Points (robot frame, mm) drawn as dots.
    title : str, optional
        The axes' title.
    """
    x0, x1 = x_range
    y0, y1 = y_range
    ax.imshow(np.asarray(ground), extent=(y1, y0, x0, x1), interpolation="bilinear")
    for s in segments:
        s = np.asarray(s, float)
        ax.plot(s[:, 1], s[:, 0], color="#1f77b4", ls="--", lw=1.3)
    if points is not None:
        p = np.asarray(points, float).reshape(-1, 2)
        ax.plot(p[:, 1], p[:, 0], "o", color="#ff00ff", ms=4)
    ax.set_xlim(y1, y0)
    ax.set_ylim(x0, x1)
    ax.set_aspect("equal")
    ax.set_xlabel("y (mm)")
    ax.set_ylabel("x (mm)")
    if title:
        ax.set_title(title)


def draw_distance_traces(ax: Axes, t: ArrayLike, series: dict, *, truth=None,
                         xlabel: str = "time (s)", ylabel: str = "distance (mm)") -> None:
    """Distances over time.

    ``series`` maps a label to ``(values, style)`` (a dict of ``plot`` options); ``truth`` (a
    number or an array) is drawn dashed.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes to draw into.
    t : array_like, shape (n,)
        The times (s).
    series : dict
        Label -> ``(values, style)``: the distances (mm) at the times and the ``ax.plot``
        options they are drawn with.
    truth : float or array_like, optional
        The true distance (mm), one or one per time.
    xlabel, ylabel : str, optional
        The axis labels.
    """
    tt = np.asarray(t, float)
    if truth is not None:
        tr = np.broadcast_to(np.asarray(truth, float), tt.shape)
        ax.plot(tt, tr, color="#2ca02c", ls="--", lw=1.6, label="true distance")
    for label, (values, style) in series.items():
        ax.plot(tt, np.asarray(values, float), label=label, **style)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)


# --------------------------------------------------------------------------- chapter 3


def draw_boxes(ax: Axes, boxes, *, facecolor: str = "C0", edgecolor: str | None = None,
               alpha: float = 0.35, lw: float = 1.0, label: str | None = None, **kw) -> None:
    """Draw the boxes of a 2D :class:`worldmodel.constraints.intervals.BoxUnion`.

    The boxes may also be given as their bounds, an ``(n, 2, 2)`` array.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes to draw into.
    boxes : BoxUnion or array_like, shape (n, 2, 2)
        The two-dimensional boxes, or their bounds ``[[x_lo, x_hi], [y_lo, y_hi]]``.
    facecolor : str, optional
        The boxes' fill colour.
    edgecolor : str, optional
        The boxes' edge colour; by default ``facecolor``.
    alpha : float, optional
        The boxes' opacity.
    lw : float, optional
        The width of the boxes' edges (points).
    label : str, optional
        A legend label, given to the first box only.
    **kw
        Passed on to each box's ``matplotlib.patches.Rectangle`` (e.g. ``ls``).

    Raises
    ------
    ValueError
        If the boxes are not two-dimensional.
    """
    bounds = np.asarray(getattr(boxes, "bounds", boxes), dtype=float)
    if bounds.size == 0:
        return
    if bounds.ndim != 3 or bounds.shape[1:] != (2, 2):
        raise ValueError(f"boxes must be 2-dimensional, got bounds of shape {bounds.shape}")
    for i, b in enumerate(bounds):
        ax.add_patch(plt.Rectangle((b[0, 0], b[1, 0]), b[0, 1] - b[0, 0], b[1, 1] - b[1, 0],
                                   facecolor=facecolor, edgecolor=edgecolor or facecolor,
                                   alpha=alpha, lw=lw, label=label if i == 0 else None, **kw))


def shade_field(ax: Axes, values: ArrayLike, extent: tuple[float, float, float, float], *,
                cmap: str = "gray", label: str | None = None, **kw):
    """Show a scalar field sampled on a regular grid (rows = y) as an image.

    E.g. d(p, C) of fig. 3.1.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes to draw into.
    values : array_like, shape (ny, nx)
        The field's values on the grid, row 0 at the lowest y.
    extent : tuple of float
        ``(x0, x1, y0, y1)``, the grid's extent.
    cmap : str, optional
        The colour map.
    label : str, optional
        If given, a colour bar with this label is added beside ``ax``.
    **kw
        Passed on to ``ax.imshow``.

    Returns
    -------
    im : matplotlib.image.AxesImage
        The image drawn.
    """
    im = ax.imshow(np.asarray(values), origin="lower", extent=extent, cmap=cmap, **kw)
    if label:
        ax.figure.colorbar(im, ax=ax, label=label)   # the axes' own figure, not plt.gcf()
    return im


def draw_soft_cuts(fig: plt.Figure, a: BoxUnion, b: BoxUnion, cuts: Sequence[BoxUnion],
                   intersection: BoxUnion, lams: Sequence[float]) -> plt.Figure:
    r"""Figure 3.5: soft-cuts :math:`A \cap_\lambda B` (3.30) of two interval constraints.

    One panel per :math:`\lambda`, each with the ordinary intersection :math:`A \cap B`, which
    lies inside the soft-cut (3.31).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The (empty) figure to draw into, e.g. the one :func:`worldmodel.book.explorer` passes.
    a, b : BoxUnion
        The two-dimensional constraints A and B (grey).
    cuts : sequence of BoxUnion
        The soft-cut :math:`A \cap_\lambda B` for each of ``lams`` (black).
    intersection : BoxUnion
        :math:`A \cap B` (orange).
    lams : sequence of float
        The interpolation parameters :math:`\lambda`, for the panels' titles.

    Returns
    -------
    matplotlib.figure.Figure
        ``fig``, with one axes per :math:`\lambda` and a common legend below them.
    """
    # constrained, the panels close together: side by side they are just 300 px wide
    fig.set_layout_engine("constrained", w_pad=0.01, wspace=0.0)
    axes = np.atleast_1d(fig.subplots(1, len(lams), sharey=True))
    for ax, lam, cut in zip(axes, lams, cuts):
        draw_boxes(ax, a, facecolor="0.6", alpha=0.5, label="A")
        draw_boxes(ax, b, facecolor="0.4", alpha=0.5, label="B")
        draw_boxes(ax, cut, facecolor="k", alpha=0.8, label=r"$A \cap_\lambda B$")
        draw_boxes(ax, intersection, facecolor="C1", alpha=0.9, label=r"$A \cap B$")
        ax.set_xlim(-0.2, 3.2)
        ax.set_ylim(-0.2, 2.7)
        ax.set_aspect("equal")
        ax.set_title(f"λ = {lam:g}")
        ax.set_xlabel("$p_x$ [–]")
    axes[0].set_ylabel("$p_y$ [–]")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=4)
    return fig


def draw_interval_hulls(fig: plt.Figure, pairs: Mapping[str, tuple[BoxUnion, BoxUnion]],
                        hulls: Mapping[str, BoxUnion], ratios: Mapping[str, float],
                        merges: Mapping[str, bool], delta: float) -> plt.Figure:
    r"""Figure 3.6: pairs of interval constraints and their interval hull (def. 3.4.3).

    The hull is drawn solid where it merges the pair by (3.41), dashed where the pair is kept
    apart.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The (empty) figure to draw into, e.g. the one :func:`worldmodel.book.explorer` passes.
    pairs : mapping of str to (BoxUnion, BoxUnion)
        The two-dimensional constraints A (blue) and B (green) of each panel, by its name
        ("a)", ...); one panel per pair, in order.
    hulls : mapping of str to BoxUnion
        The interval hull of each pair.
    ratios : mapping of str to float
        The enlargement factor :math:`Amb(H)/Amb(A \cup B)` of each pair, for the titles.
    merges : mapping of str to bool
        Whether each pair is merged (the factor is at most ``delta``).
    delta : float
        The maximal enlargement factor :math:`\delta`, for the title.

    Returns
    -------
    matplotlib.figure.Figure
        ``fig``, with one axes per pair, two a row.
    """
    # two panels a row: four in a row would each be far narrower than the book's 300 px
    cols = min(2, len(pairs))
    fig.set_layout_engine("constrained", w_pad=0.01, wspace=0.0, hspace=0.0)
    axes = fig.subplots(-(-len(pairs) // cols), cols, squeeze=False).ravel()
    for ax in axes[len(pairs):]:
        ax.set_visible(False)
    for ax, (name, (a, b)) in zip(axes, pairs.items()):
        merged = merges[name]
        draw_boxes(ax, a, facecolor="C0", alpha=0.4)
        draw_boxes(ax, b, facecolor="C2", alpha=0.4)
        draw_boxes(ax, hulls[name], facecolor="none", edgecolor="C3" if merged else "0.6",
                   alpha=1, lw=2, ls="-" if merged else "--")
        ax.set_xlim(-0.3, 3.3)
        ax.set_ylim(-0.3, 2.8)
        ax.set_aspect("equal")
        ax.axis("off")
        ax.set_title(f"{name} ratio {ratios[name]:.2f}:\n"
                     + ("merged" if merged else "kept apart"))
    fig.suptitle(f"merged where the ratio Amb(H)/Amb(A∪B) ≤ δ = {delta:g}")
    return fig


# --------------------------------------------------------------------------- chapter 4

FIELD_GREEN = "#cfe8c4"
LINE_WHITE = "#ffffff"
POST_COLOURS = {"blue": "#1f77b4", "yellow": "#e6b800"}


def draw_field(ax: Axes, field, *, carpet: bool = True, labels: bool = False) -> None:
    """Draw a :class:`worldmodel.core.field.Field`: carpet, white lines, posts or pylons.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes to draw into; its limits are set to the carpet (mm).
    field : Field
        The field to draw.
    carpet : bool, optional
        Whether to draw the green carpet.
    labels : bool, optional
        Whether to write each landmark's name beside it.
    """
    if carpet:
        cl, cw = field.carpet_length, field.carpet_width
        ax.add_patch(plt.Rectangle((-cl / 2, -cw / 2), cl, cw, facecolor=FIELD_GREEN,
                                   edgecolor="none", zorder=0))
    lw = max(1.0, field.line_width / 25.0)
    for seg in field.segments:
        ax.plot(seg[:, 0], seg[:, 1], color=LINE_WHITE, lw=lw, solid_capstyle="butt", zorder=1)
    for lm in field.landmarks:
        if lm.kind == "post":
            c = POST_COLOURS.get(lm.colour, "k")
            ax.plot(lm.x, lm.y, "o", ms=7, color=c, mec="k", zorder=5)
        else:
            top, bottom = lm.colour.split("-")
            pal = {"pink": "#ff69b4", "yellow": "#e6b800", "blue": "#1f77b4"}
            ax.plot(lm.x, lm.y, "o", ms=10, color=pal.get(top, "k"), mec="k", zorder=5)
            ax.plot(lm.x, lm.y, "o", ms=5, color=pal.get(bottom, "k"), mec="none", zorder=6)
        if labels:
            ax.annotate(lm.name, (lm.x, lm.y), textcoords="offset points", xytext=(4, 4))
    hx, hy = field.carpet_length / 2, field.carpet_width / 2
    ax.set_xlim(-hx - 100, hx + 100)
    ax.set_ylim(-hy - 100, hy + 100)
    ax.set_aspect("equal")
    # at most about five ticks: a field map is often a third or half of the column wide
    ax.xaxis.set_major_locator(plt.MaxNLocator(5, steps=[1, 2, 2.5, 5, 10]))
    ax.yaxis.set_major_locator(plt.MaxNLocator(5, steps=[1, 2, 2.5, 5, 10]))
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")


def draw_robot(ax: Axes, pose, *, color: str = "k", size: float = 180.0, label: str | None = None,
               **kw) -> None:
    """A robot at a :class:`~worldmodel.core.geometry.Pose2D`: a circle with a heading arrow.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes to draw into.
    pose : Pose2D
        The robot's pose (mm, rad).
    color : str, optional
        The colour of the circle and the arrow.
    size : float, optional
        The circle's diameter and the arrow's length (mm).
    label : str, optional
        A legend label for the circle.
    **kw
        Passed on to the circle's ``matplotlib.patches.Circle``.
    """
    x, y, a = pose.x, pose.y, pose.alpha
    ax.add_patch(plt.Circle((x, y), size / 2, facecolor="none", edgecolor=color, lw=1.5,
                            zorder=7, label=label, **kw))
    ax.annotate("", (x + size * math.cos(a), y + size * math.sin(a)), (x, y),
                arrowprops=dict(arrowstyle="-|>", color=color, lw=1.5), zorder=7)


def draw_percepts(ax: Axes, pose, percepts, *, line_color: str = "k",
                  landmark_color: str = "C3", false_color: str = "C1") -> None:
    """Draw percepts (robot coordinates) as seen from ``pose``.

    Thick segments for lines, rays for landmarks; false positives (simulator ground truth) in
    another colour.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes to draw into.
    pose : Pose2D
        The pose from which the percepts are seen (mm, rad).
    percepts : sequence of LinePercept or LandmarkPercept
        The percepts, in robot coordinates (mm).
    line_color : str, optional
        The colour of the line percepts.
    landmark_color : str, optional
        The colour of the landmark percepts' rays.
    false_color : str, optional
        The colour of the false positives.
    """
    from worldmodel.localization.percepts import LandmarkPercept, LinePercept

    for p in percepts:
        c = false_color if p.false_positive else None
        if isinstance(p, LinePercept):
            w = pose @ p.points
            ax.plot(w[:, 0], w[:, 1], color=c or line_color, lw=3.0, zorder=6,
                    solid_capstyle="round")
        elif isinstance(p, LandmarkPercept):
            w = pose @ p.point
            ax.plot([pose.x, w[0]], [pose.y, w[1]], ls="--", lw=1.0,
                    color=c or landmark_color, zorder=6)


def draw_belief(ax: Axes, boxes, *, facecolor: str = "0.45", edgecolor: str = "k",
                alpha: float = 0.35, lw: float = 0.6, label: str | None = None) -> None:
    """Draw the (x, y) projection of a belief over (x, y, alpha) (a k = 3 BoxUnion).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes to draw into.
    boxes : BoxUnion or array_like, shape (n, 3, 2)
        The belief, or its bounds.
    facecolor : str, optional
        The boxes' fill colour.
    edgecolor : str, optional
        The boxes' edge colour.
    alpha : float, optional
        The boxes' opacity.
    lw : float, optional
        The width of the boxes' edges (points).
    label : str, optional
        A legend label, given to the first box only.
    """
    b = np.asarray(getattr(boxes, "bounds", boxes), dtype=float)
    if b.size == 0:
        return
    draw_boxes(ax, b[:, :2, :], facecolor=facecolor, edgecolor=edgecolor, alpha=alpha, lw=lw,
               label=label)


def draw_particles(ax: Axes, particles: ArrayLike, weights: ArrayLike | None = None, *,
                   color: str = "C0", length: float = 90.0, label: str | None = None) -> None:
    """Particles ``(n, 3)`` as short heading strokes; dot size follows the weight.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes to draw into.
    particles : array_like, shape (n, 3)
        The particles' poses ``(x, y, alpha)`` (mm, rad).
    weights : array_like, shape (n,), optional
        The particles' weights; by default all equal.
    color : str, optional
        The colour of the dots and strokes.
    length : float, optional
        The length of the heading strokes (mm).
    label : str, optional
        A legend label for the dots.
    """
    p = np.asarray(particles, dtype=float)
    if p.size == 0:
        return
    w = np.ones(len(p)) if weights is None else np.asarray(weights, dtype=float)
    s = 4.0 + 40.0 * w / max(float(w.max()), 1e-300)
    ax.scatter(p[:, 0], p[:, 1], s=s, color=color, zorder=8, label=label, lw=0)
    dx, dy = length * np.cos(p[:, 2]), length * np.sin(p[:, 2])
    ax.quiver(p[:, 0], p[:, 1], dx, dy, color=color, angles="xy", scale_units="xy", scale=1,
              width=0.002, zorder=8)


def _label(ax: Axes, xy, text: str, offset=(4, 4), **kw) -> None:
    ax.annotate(text, xy, textcoords="offset points", xytext=offset, **kw)


def draw_post_measurement(field, pose, posts, percepts) -> plt.Figure:
    """Figure 4.1: a robot measuring distance and bearing to goal posts.

    Panels: (a) a robot on the field measuring distance and bearing to goal posts; (b) the same
    geometry close up with ``d`` and ``beta`` marked. ``percepts`` are the
    :class:`~worldmodel.localization.percepts.LandmarkPercept` of ``posts`` (same order).

    Parameters
    ----------
    field : Field
        The field of panel a).
    pose : Pose2D
        The robot's pose (mm, rad).
    posts : sequence of PointLandmark
        The goal posts measured.
    percepts : sequence of LandmarkPercept
        The measurement of each of ``posts``, in the same order.

    Returns
    -------
    fig : matplotlib.figure.Figure
        A new figure with the two panels.
    """
    # stacked: side by side the panels would be narrower than the book's 300 px
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(5.6, 8.0), layout="constrained")
    draw_field(ax1, field)
    draw_robot(ax1, pose)
    for lm, p in zip(posts, percepts):
        ax1.plot([pose.x, lm.x], [pose.y, lm.y], "--", color="C3", lw=1)
    ax1.set_title("a) robot and goal posts")
    # b) close-up in world coordinates
    draw_robot(ax2, pose, size=120)
    a = pose.alpha
    ax2.plot([pose.x, pose.x + 900 * math.cos(a)], [pose.y, pose.y + 900 * math.sin(a)],
             color="0.5", lw=0.8)
    _label(ax2, (pose.x + 900 * math.cos(a), pose.y + 900 * math.sin(a)), "heading α")
    for k, (lm, p) in enumerate(zip(posts, percepts)):
        c = POST_COLOURS.get(lm.colour, "k")
        ax2.plot([pose.x, lm.x], [pose.y, lm.y], "-", color=c, lw=1.2)
        ax2.plot(lm.x, lm.y, "o", color=c, mec="k", ms=8)
        mid = (0.5 * (pose.x + lm.x), 0.5 * (pose.y + lm.y))
        # above the first ray, below the others: off the rays and inside the axes
        _label(ax2, mid, f"d{k + 1} = {p.distance:.0f} mm", offset=(0, -6) if k else (-4, 4),
               ha="center" if k else "right", va="top" if k else "bottom")
        r = 300 + 120 * k
        th = np.linspace(a, a + p.bearing, 40)
        ax2.plot(pose.x + r * np.cos(th), pose.y + r * np.sin(th), color=c, lw=1)
        _label(ax2, (pose.x + r * math.cos(th[-1]), pose.y + r * math.sin(th[-1])),
               f"β{k + 1} = {math.degrees(p.bearing):.1f}°")
    ax2.set_aspect("equal")
    ax2.set_title("b) distance d and bearing β")
    ax2.set_xlabel("x (mm)")
    ax2.set_ylabel("y (mm)")
    return fig


def draw_line_landmark_geometry(landmark, pose) -> plt.Figure:
    """Figure 4.2: the geometry of a line landmark ``(d, beta, t_min, t_max)`` and a robot.

    The robot is at ``pose``: p0 = d eta, the ends p1, p2, the foot q, d' and beta'.

    Parameters
    ----------
    landmark : LineLandmark
        The line landmark.
    pose : Pose2D
        The robot's pose (mm, rad).

    Returns
    -------
    fig : matplotlib.figure.Figure
        A new figure with the geometry.
    """
    fig, ax = plt.subplots(figsize=(6.5, 5.5))
    t = np.linspace(landmark.t_min - 1500, landmark.t_max + 1500, 2)
    g = landmark.point(t)
    ax.plot(g[:, 0], g[:, 1], color="0.6", lw=1, ls="--", label="$g_L$")
    p1, p2 = landmark.endpoints
    ax.plot([p1[0], p2[0]], [p1[1], p2[1]], color="k", lw=4, solid_capstyle="butt",
            label="segment L")
    p0 = landmark.p0
    ax.plot([0, p0[0]], [0, p0[1]], color="C2", lw=1)
    # names beside the segment, not on it: above-left of p0 and p1, below-right of p2 and q
    for name, pt, offset, ha, va in (("$p_0 = d\\eta$", p0, (-6, 6), "right", "bottom"),
                                     ("$p_1$", p1, (-6, 6), "right", "bottom"),
                                     ("$p_2$", p2, (6, -6), "left", "top"),
                                     ("origin", (0, 0), (4, 4), "left", "bottom")):
        ax.plot(*pt, "o", color="k", ms=4)
        _label(ax, pt, name, offset=offset, ha=ha, va=va)
    q = landmark.projection(pose.x, pose.y)
    ax.plot([pose.x, q[0]], [pose.y, q[1]], color="C3", lw=1.2)
    ax.plot(*q, "o", color="C3", ms=5)
    _label(ax, q, "q", offset=(6, -6), va="top", color="C3")
    d_loc, b_loc, _, _ = landmark.local(pose.x, pose.y, pose.alpha)
    _label(ax, (0.5 * (pose.x + q[0]), 0.5 * (pose.y + q[1])), f"d' = {float(d_loc):.0f}",
           color="C3")
    draw_robot(ax, pose, size=160)
    _label(ax, (pose.x, pose.y), f"p, β' = {math.degrees(float(b_loc)):.0f}°", offset=(6, -14))
    e, n = landmark.eta, landmark.nu
    for vec, name, c, offset in ((e, "η", "C0", (4, 4)), (n, "ν", "C1", (4, -14))):
        ax.annotate("", p0 + 500 * vec, p0, arrowprops=dict(arrowstyle="-|>", color=c))
        _label(ax, p0 + 500 * vec, name, offset=offset, color=c)
    ax.set_aspect("equal")
    ax.legend(loc="lower right")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    fig.tight_layout()
    return fig


def draw_line_local_view(landmark, pose, seen: tuple[float, float]) -> plt.Figure:
    """Figure 4.3: a line landmark seen from the robot.

    Top: the field with the seen part q1-q2 of the segment; bottom: the percept
    ``(d', beta', t'_min, t'_max)`` in robot coordinates. ``seen`` = (t0, t1), the seen part
    as parameters of the landmark.

    Parameters
    ----------
    landmark : LineLandmark
        The line landmark.
    pose : Pose2D
        The robot's pose (mm, rad).
    seen : tuple of float
        ``(t0, t1)``, the ends of the seen part as parameters of the landmark (mm).

    Returns
    -------
    fig : matplotlib.figure.Figure
        A new figure with the field (top) and the robot's view (bottom).
    """
    from worldmodel.core.field import local_line_points
    from worldmodel.localization.percepts import LinePercept

    # stacked: side by side the panels would be narrower than the book's 300 px
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(5.6, 8.0), layout="constrained")
    p1, p2 = landmark.endpoints
    ax1.plot([p1[0], p2[0]], [p1[1], p2[1]], color="0.6", lw=4, solid_capstyle="butt")
    q12 = landmark.point(np.array(seen))
    ax1.plot(q12[:, 0], q12[:, 1], color="k", lw=4, solid_capstyle="butt")
    for name, pt in (("$q_1$", q12[0]), ("$q_2$", q12[1])):
        _label(ax1, pt, name, offset=(6, -6), va="top")
    draw_robot(ax1, pose, size=160)
    q = landmark.projection(pose.x, pose.y)
    ax1.plot([pose.x, q[0]], [pose.y, q[1]], color="C3", lw=1)
    _label(ax1, q, "q", color="C3")
    ax1.set_aspect("equal")
    ax1.set_xlabel("x (mm)")
    ax1.set_ylabel("y (mm)")
    ax1.set_title("field")
    local = pose.inverse() @ q12
    perc = LinePercept.from_points(local[0], local[1])
    ends = local_line_points(perc.d, perc.beta, np.array([perc.t_min - 800, perc.t_max + 800]))
    ax2.plot(ends[:, 0], ends[:, 1], color="0.6", lw=1, ls="--")
    ax2.plot(perc.points[:, 0], perc.points[:, 1], color="k", lw=4, solid_capstyle="butt")
    foot = local_line_points(perc.d, perc.beta, 0.0)
    ax2.plot([0, foot[0]], [0, foot[1]], color="C3", lw=1)
    _label(ax2, foot, "q", color="C3")
    ax2.annotate("", (250, 0), (0, 0), arrowprops=dict(arrowstyle="-|>", color="k"))
    ax2.annotate("", (0, 250), (0, 0), arrowprops=dict(arrowstyle="-|>", color="k"))
    _label(ax2, (250, 0), "x (ahead)")
    _label(ax2, (0, 250), "y (left)")
    ax2.set_title(f"robot: d' = {perc.d:.0f}, β' = {math.degrees(perc.beta):.0f}°,\n"
                  f"t' = [{perc.t_min:.0f}, {perc.t_max:.0f}]")
    ax2.set_aspect("equal")
    ax2.set_xlabel("$x_R$ (mm)")
    ax2.set_ylabel("$y_R$ (mm)")
    return fig


def draw_line_boxes_figure(field, pose, percepts, boxes_one, boxes_two) -> plt.Figure:
    """Figure 4.6: a) the boxes of the first seen segment, b) the propagation of two.

    Parameters
    ----------
    field : Field
        The field drawn under both panels.
    pose : Pose2D
        The robot's pose (mm, rad).
    percepts : sequence of LinePercept
        The seen segments; panel a) shows the first only.
    boxes_one, boxes_two : BoxUnion
        The beliefs over (x, y, alpha) after the first segment and after both.

    Returns
    -------
    fig : matplotlib.figure.Figure
        A new figure with the two panels.
    """
    # stacked: side by side the panels would be narrower than the book's 300 px
    fig, axes = plt.subplots(2, 1, figsize=(4.8, 6.8), sharex=True, layout="constrained")
    for ax, boxes, title, fc in ((axes[0], boxes_one, "a) one seen segment", "0.55"),
                                 (axes[1], boxes_two, "b) two segments propagated", "k")):
        draw_field(ax, field)
        draw_belief(ax, boxes, facecolor=fc, alpha=0.45 if fc == "k" else 0.3)
        draw_percepts(ax, pose, percepts[:1] if ax is axes[0] else percepts)
        draw_robot(ax, pose, color="C3")
        ax.set_title(title)
    axes[0].set_xlabel("")
    return fig


def draw_odometry_figure(box, moved, grown, step) -> plt.Figure:
    """Figure 4.5: a) a box moved with the odometry, b) the moved box enlarged.

    The dashed box is the initial constraint; the arrow the robot's step from the box's
    centre.

    Parameters
    ----------
    box : BoxUnion
        The initial constraint, one box over (x, y, alpha).
    moved : BoxUnion
        ``box`` moved with the odometry.
    grown : BoxUnion
        ``moved`` enlarged.
    step : Pose2D
        The robot's odometry step (mm, rad), relative to its pose.

    Returns
    -------
    fig : matplotlib.figure.Figure
        A new figure with the two panels.
    """
    from worldmodel.core.geometry import Pose2D

    # stacked: side by side the panels would be narrower than the book's 300 px
    fig, axes = plt.subplots(2, 1, figsize=(4.8, 6.4), sharex=True, sharey=True,
                             layout="constrained")
    c = box.centres[0]
    end = Pose2D(*c) @ step
    for ax, new, title in ((axes[0], moved, "a) moved"), (axes[1], grown, "b) enlarged")):
        draw_boxes(ax, box.bounds[:, :2, :], facecolor="none", edgecolor="k", alpha=1.0,
                   lw=1.2, ls="--")
        if ax is axes[1]:
            draw_boxes(ax, moved.bounds[:, :2, :], facecolor="none", edgecolor="0.5",
                       alpha=1.0, lw=0.8, ls=":")
        draw_boxes(ax, new.bounds[:, :2, :], facecolor="0.6", edgecolor="k", alpha=0.5)
        ax.annotate("", (end.x, end.y), (c[0], c[1]),
                    arrowprops=dict(arrowstyle="-|>", color="C3", lw=1.5))
        ax.set_aspect("equal")
        ax.set_title(title)
        ax.set_ylabel("y (mm)")
    axes[1].set_xlabel("x (mm)")
    axes[0].autoscale_view()
    return fig


def draw_error_traces(runs: dict, *, marks=(), ax: Axes | None = None,
                      ylabel: str = "position error (mm)") -> plt.Figure:
    """Position error over the frames for several replays (``{label: Replay}``).

    Vertical lines at ``marks`` (e.g. a kidnapping).

    Parameters
    ----------
    runs : dict
        Label -> :class:`~worldmodel.simulation.harness.Replay`, one trace each.
    marks : sequence of int, optional
        The frames at which dashed vertical lines are drawn.
    ax : matplotlib.axes.Axes, optional
        The axes to draw into; by default one of a new figure.
    ylabel : str, optional
        The y axis' label.

    Returns
    -------
    fig : matplotlib.figure.Figure
        The figure of ``ax``, or the new figure.
    """
    if ax is None:
        fig, ax = plt.subplots(figsize=(7.0, 3.2))
    else:
        fig = ax.figure
    for i, (label, run) in enumerate(runs.items()):
        ax.plot(np.asarray(run.position_errors), lw=1.2, color=f"C{i}", label=label)
    for m in marks:
        ax.axvline(m, color="k", ls="--", lw=1)
    ax.set_xlabel("time (frame)")
    ax.set_ylabel(ylabel)
    ax.set_yscale("log")
    ax.legend(loc="best", framealpha=0.85)
    fig.tight_layout()
    return fig


def draw_line_constraint_region(landmark, regions, *, unit: str = "–") -> plt.Figure:
    """Figure 4.4: the position part of a line constraint.

    Distance band (light), shift band (darker) and their intersection (darkest) on each side
    of the landmark; ``regions`` is
    :func:`worldmodel.localization.percept_constraints.line_position_region`'s output.
    ``unit`` labels the axes (the thesis' example is in plain numbers: "–").

    Parameters
    ----------
    landmark : LineLandmark
        The line landmark, drawn as a thick segment.
    regions : sequence of LineRegionSide
        The region on each side of the landmark.
    unit : str, optional
        The unit in the axis labels.

    Returns
    -------
    fig : matplotlib.figure.Figure
        A new figure with the regions.
    """
    fig, ax = plt.subplots(figsize=(6.5, 6))
    for side in regions:
        ax.add_patch(plt.Polygon(side.distance_band, closed=True, facecolor="0.85",
                                 edgecolor="0.7", lw=0.6, zorder=1))
        if side.shift_band is not None:
            ax.add_patch(plt.Polygon(side.shift_band, closed=True, facecolor="0.65",
                                     edgecolor="0.5", lw=0.6, alpha=0.7, zorder=2))
        if side.intersection is not None:
            ax.add_patch(plt.Polygon(side.intersection, closed=True, facecolor="0.3",
                                     edgecolor="k", lw=0.8, zorder=3))
    p1, p2 = landmark.endpoints
    ax.plot([p1[0], p2[0]], [p1[1], p2[1]], color="k", lw=4, solid_capstyle="butt", zorder=4)
    ax.plot(0, 0, "k+", ms=10)
    _label(ax, (0, 0), "origin")
    ax.autoscale_view()
    ax.set_aspect("equal")
    ax.set_xlabel(f"x [{unit}]")
    ax.set_ylabel(f"y [{unit}]")
    fig.tight_layout()
    return fig


def draw_simulator_view(ax: Axes, field, pose, view, percepts, boxes=None, *,
                        title: str | None = None) -> None:
    """One simulator view (figure 4.7).

    The field, the robot's view sector (``view`` a
    :class:`worldmodel.simulation.simulator.ViewModel`), its percepts and the resulting
    position boxes.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes to draw into.
    field : Field
        The field.
    pose : Pose2D
        The robot's pose (mm, rad).
    view : ViewModel
        The robot's limited view, drawn as its sector on the ground.
    percepts : sequence of LinePercept or LandmarkPercept
        The percepts of the view (robot coordinates).
    boxes : BoxUnion, optional
        The resulting belief over (x, y, alpha).
    title : str, optional
        The axes' title.
    """
    draw_field(ax, field)
    if boxes is not None:
        draw_belief(ax, boxes, facecolor="0.35", alpha=0.45)
    poly = pose @ view.footprint()
    ax.fill(poly[:, 0], poly[:, 1], color="C0", alpha=0.12, lw=0)
    ax.plot(poly[:, 0], poly[:, 1], color="C0", lw=0.6)
    draw_percepts(ax, pose, percepts)
    draw_robot(ax, pose, color="C3")
    if title:
        ax.set_title(title)


def draw_step_times(example: dict, pooled: dict | None = None) -> plt.Figure:
    """Figure 4.8: computation time per step.

    ``example`` maps a label to one :class:`~worldmodel.simulation.harness.Replay`: panel a) shows
    its step times over the frames (grey, then black, as in the thesis). ``pooled`` maps a
    label to the step times (s) of many runs: panel b) shows their distribution (the share of
    steps faster than a time, log axis) with the median, p90 and p99 marked.

    Parameters
    ----------
    example : dict
        Label -> :class:`~worldmodel.simulation.harness.Replay`, for panel a).
    pooled : dict, optional
        Label -> array_like of step times (s), for panel b); without it, panel a) only.

    Returns
    -------
    fig : matplotlib.figure.Figure
        A new figure with one or two panels.
    """
    nrows = 1 if pooled is None else 2
    fig, axes = plt.subplots(nrows, 1, figsize=(7.0, 3.3 * nrows), squeeze=False)
    styles = [dict(color="0.6", lw=1.2), dict(color="k", lw=1.0), dict(color="C0", lw=1.0)]
    ax = axes[0, 0]
    for i, (label, run) in enumerate(example.items()):
        ax.plot(1000 * np.asarray(run.step_times), label=label, **styles[i % 3])
    ax.set_xlabel("time (frame)")
    ax.set_ylabel("time per step (ms)")
    ax.set_yscale("log")
    ax.legend(loc="upper right", framealpha=0.85)
    ax.set_title("a) one log" if pooled is not None else "")
    if pooled is not None:
        ax = axes[1, 0]
        for i, (label, times) in enumerate(pooled.items()):
            t = np.sort(1000 * np.asarray(times, dtype=float).ravel())
            st = styles[i % 3]
            ax.plot(t, np.arange(1, t.size + 1) / t.size, label=label, **st)
            for q, mk in ((50, "o"), (90, "s"), (99, "^")):
                v = np.percentile(t, q)
                ax.plot(v, q / 100, mk, color=st["color"], ms=5)
        ax.set_xscale("log")
        ax.set_xlabel("time per step (ms)")
        ax.set_ylabel("steps at most this slow [–]")
        ax.set_title("b) all logs (marks: median, p90, p99)")
        ax.grid(alpha=0.3)
        ax.legend(loc="lower right", framealpha=0.85)
    fig.tight_layout()
    return fig


def draw_speed_coverage(runs: Mapping[str, tuple[Array, Array, Array, str]], *,
                        target: float = 0.99) -> plt.Figure:
    """The share of frames that keep the truth against the translation and the turn per frame.

    Two stacked panels: the share against the translation per frame (mean over the turns,
    the range over them shaded) and against the turn (mean over the translations).

    Parameters
    ----------
    runs : mapping
        Label -> ``(speeds, turns, kept, style)``: the grid's translations (mm per frame) and
        turns (rad per frame), the shares kept ``(len(speeds), len(turns))`` (0 to 1) and a
        matplotlib format string.
    target : float, optional
        The wanted share (0 to 1), marked by a dashed line.

    Returns
    -------
    fig : matplotlib.figure.Figure
        A new figure with the two panels.
    """
    fig, axes = plt.subplots(2, 1, figsize=(7.0, 6.0))
    for label, (speeds, turns, kept, style) in runs.items():
        k = 100 * np.asarray(kept, dtype=float)
        sp, tn = np.asarray(speeds, dtype=float), np.asarray(turns, dtype=float)
        for ax, x, axis in ((axes[0], sp / 1000.0, 1), (axes[1], tn, 0)):
            line, = ax.plot(x, k.mean(axis=axis), style, label=label)
            ax.fill_between(x, k.min(axis=axis), k.max(axis=axis), color=line.get_color(),
                            alpha=0.15, lw=0)
    for ax in axes:
        ax.axhline(100 * target, color="C3", ls="--", lw=1)
        ax.set_ylabel("frames keeping the truth (%)")
        ax.set_ylim(top=101)
    axes[0].set_xlabel("translation per frame (m)")
    axes[0].set_title("a) against the translation (mean over the turns, range shaded)")
    axes[1].set_xlabel("turn per frame (rad)")
    axes[1].set_title("b) against the turn (mean over the translations, range shaded)")
    axes[0].legend(loc="lower left")
    fig.tight_layout()
    return fig


def draw_coverage_vs_tolerance(factors: ArrayLike, coverage: ArrayLike, errors: ArrayLike,
                               *, default: float = 1.0, target: float = 0.99) -> plt.Figure:
    """Coverage and error of the point estimate against a factor on all tolerances.

    The share of frames whose constraint contains the true pose (left) and the point
    estimate's error (right) against a factor on all tolerances epsilon; ``coverage`` and
    ``errors`` are ``(len(factors), runs)`` arrays (one column per seed).

    Parameters
    ----------
    factors : array_like, shape (n,)
        The factors on every tolerance.
    coverage : array_like, shape (n, runs)
        The share of frames (0 to 1) whose constraint contains the true pose.
    errors : array_like, shape (n, runs)
        The mean position error (mm) of the point estimate.
    default : float, optional
        The default factor, marked by a dotted vertical line.
    target : float, optional
        The wanted coverage (0 to 1), marked by a dashed horizontal line.

    Returns
    -------
    fig : matplotlib.figure.Figure
        A new figure with the two panels.
    """
    f = np.asarray(factors, dtype=float)
    c = np.asarray(coverage, dtype=float)
    e = np.asarray(errors, dtype=float)
    fig, axes = plt.subplots(2, 1, figsize=(7.0, 5.6), sharex=True)
    ax = axes[0]
    ax.plot(f, 100 * c.mean(axis=1), "o-", color="k")
    ax.fill_between(f, 100 * c.min(axis=1), 100 * c.max(axis=1), color="0.8", lw=0)
    ax.axhline(100 * target, color="C3", ls="--", lw=1)
    ax.axvline(default, color="0.5", ls=":", lw=1)
    ax.set_ylabel("truth in the set (%)")
    ax.set_title("a) coverage (mean, range over the seeds)")
    ax = axes[1]
    ax.plot(f, e.mean(axis=1), "o-", color="k")
    ax.fill_between(f, e.min(axis=1), e.max(axis=1), color="0.8", lw=0)
    ax.axvline(default, color="0.5", ls=":", lw=1)
    ax.set_xlabel("factor on every tolerance ε (1 = the default) [–]")
    ax.set_ylabel("mean position error (mm)")
    ax.set_title("b) error of the point estimate")
    fig.tight_layout()
    return fig


def draw_scaling(percepts: dict, boxes: dict) -> plt.Figure:
    """The constraint step's cost against percepts per frame and boxes of the belief.

    The constraint step's cost (µs) against percepts per frame (left) and against boxes of
    the belief (right), with and without the box budget. Each argument maps the x value to
    ``{"budget_us", "no_budget_us"}``.

    Parameters
    ----------
    percepts : dict
        Number of percepts in the frame -> ``{"budget_us": ..., "no_budget_us": ...}``, the
        time per step (µs) with and without the budget.
    boxes : dict
        Number of boxes of the belief before the step -> the same.

    Returns
    -------
    fig : matplotlib.figure.Figure
        A new figure with the two panels.
    """
    fig, axes = plt.subplots(2, 1, figsize=(7.0, 5.8))
    for ax, data, xl in ((axes[0], percepts, "percepts in the frame (count)"),
                         (axes[1], boxes, "boxes of the belief before the step (count)")):
        x = np.array(sorted(data))
        ax.plot(x, [data[k]["budget_us"] for k in x], "o-", color="k", label="with the budget (60)")
        ax.plot(x, [data[k]["no_budget_us"] for k in x], "s--", color="0.55",
                label="without a budget")
        ax.set_xlabel(xl)
        ax.set_ylabel("time per step (µs)")
        ax.set_yscale("log")
        ax.legend(loc="best", framealpha=0.85)
    axes[1].set_xscale("log")
    axes[0].set_title("a) cost per percept")
    axes[1].set_title("b) cost per box")
    fig.tight_layout()
    return fig


def draw_traces(field, runs: dict, truth: ArrayLike) -> plt.Figure:
    """Figure 4.9: the estimated traces of each replay against the true trajectory.

    Parameters
    ----------
    field : Field
        The field drawn under each panel.
    runs : dict
        Label -> :class:`~worldmodel.simulation.harness.Replay`, one panel each.
    truth : array_like, shape (n, 2) or (n, 3)
        The true poses; their ``(x, y)`` (mm) are drawn.

    Returns
    -------
    fig : matplotlib.figure.Figure
        A new figure with one panel per replay.
    """
    t = np.asarray(truth, dtype=float)
    n = len(runs)
    # stacked: two maps a row would each be narrower than the book's 300 px
    fig, axes = plt.subplots(n, 1, figsize=(4.6, 2.85 * n + 0.5), sharex=True, squeeze=False,
                             layout="constrained")
    axes = axes.ravel()
    letters = "abcdefgh"
    for i, (ax, (label, run)) in enumerate(zip(axes, runs.items())):
        draw_field(ax, field)
        ax.plot(t[:, 0], t[:, 1], color="0.5", lw=3, alpha=0.7, label="ground truth")
        e = np.asarray(run.estimates)
        ax.plot(e[:, 0], e[:, 1], color="k", lw=0.9, label=label)
        ax.set_title(f"{letters[i]}) {label}", loc="left")
    for ax in axes[:-1]:
        ax.set_xlabel("")       # the x axis is shared: labelled once, below
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles[:1], labels[:1], loc="outside lower right")
    return fig


def draw_aibo_figure(field, pose, percepts, locator, pf, *,
                     pf_title: str = "c) MCPF, 100 particles") -> plt.Figure:
    """Figure 4.10: the constraints and the particles of one frame.

    Panels: a) the percept constraints of one frame, b) the propagated constraint
    (``locator.boxes``, its components outlined thick), c) the particles of ``pf``.

    Parameters
    ----------
    field : Field
        The field drawn under each panel.
    pose : Pose2D
        The robot's true pose (mm, rad).
    percepts : sequence of LinePercept or LandmarkPercept
        The percepts of the frame.
    locator : ConstraintLocator
        The constraint locator after the frame's step.
    pf : ParticleFilter
        The particle filter after the same step.
    pf_title : str, optional
        The title of panel c).

    Returns
    -------
    fig : matplotlib.figure.Figure
        A new figure with the three panels.
    """
    from worldmodel.localization.constraint_locator import components

    # stacked: two maps a row would each be narrower than the book's 300 px
    fig, axes = plt.subplots(3, 1, figsize=(4.6, 9.2), sharex=True, layout="constrained")
    cons = [locator.percept_constraint(p) for p in percepts]
    ax = axes[0]
    draw_field(ax, field)
    for c in cons:
        draw_belief(ax, c, facecolor="0.55", alpha=0.25, lw=0.3)
    draw_percepts(ax, pose, percepts)
    draw_robot(ax, pose, color="C3")
    ax.set_title("a) pylon and line constraints", loc="left")
    ax = axes[1]
    draw_field(ax, field)
    draw_belief(ax, locator.boxes, facecolor="0.3", alpha=0.5)
    for comp in components(locator.boxes):
        h = locator.boxes[comp].hull().bounds[0]
        ax.add_patch(plt.Rectangle((h[0, 0], h[1, 0]), h[0, 1] - h[0, 0], h[1, 1] - h[1, 0],
                                   facecolor="none", edgecolor="k", lw=2.5, zorder=9))
    draw_robot(ax, pose, color="C3")
    ax.set_title("b) after one step", loc="left")
    ax = axes[2]
    draw_field(ax, field)
    draw_particles(ax, pf.particles, pf.weights)
    draw_robot(ax, pose, color="C3")
    ax.set_title(pf_title, loc="left")
    for ax in axes[:-1]:
        ax.set_xlabel("")       # the x axis is shared: labelled once, below
    return fig


def draw_area_timeline(area: ArrayLike, n_consistent: ArrayLike, n_inconsistent: ArrayLike,
                       percepts_per_frame) -> plt.Figure:
    """Figure 4.11: the area of the position constraint (m^2) over time.

    The percepts of each frame (posts, lines, false lines); the counts of consistent and
    inconsistent percepts. Shaded orange: frames in which percepts arrived but none was
    consistent (they are rejected and the boundaries increased); light grey: frames without
    any percept.

    Parameters
    ----------
    area : array_like, shape (n,)
        The area of the position constraint in each frame (m^2).
    n_consistent, n_inconsistent : array_like, shape (n,)
        The number of consistent and of inconsistent percepts in each frame.
    percepts_per_frame : sequence of sequence of LinePercept or LandmarkPercept
        The percepts of each frame.

    Returns
    -------
    fig : matplotlib.figure.Figure
        A new figure with the three panels.
    """
    from worldmodel.localization.percepts import LandmarkPercept, LinePercept

    area = np.asarray(area, dtype=float)
    nc, ni = np.asarray(n_consistent), np.asarray(n_inconsistent)
    t = np.arange(len(area))
    fig, axes = plt.subplots(3, 1, figsize=(7.0, 6.2), sharex=True,
                             gridspec_kw=dict(height_ratios=[2.2, 1.2, 1.2]))
    rejected = (nc == 0) & (ni > 0)
    empty = (nc == 0) & (ni == 0)
    for mask, colour, alpha in ((empty, "0.6", 0.12), (rejected, "C1", 0.3)):
        for ax in axes:
            for start, stop in true_runs(np.asarray(mask, dtype=bool)):
                ax.axvspan(start - 0.5, stop - 0.5, color=colour, alpha=alpha, lw=0)
    axes[0].plot(t, area, color="k", lw=1.2)
    axes[0].plot(t[rejected], area[rejected], "o", color="C1", ms=4,
                 label="all percepts rejected")
    axes[0].set_yscale("log")
    axes[0].set_ylabel("area (m²)")
    axes[0].legend(loc="upper right", framealpha=0.85)
    rows = {"goal post": 2, "line": 1, "false line": 0}
    for k, per in enumerate(percepts_per_frame):
        for p in per:
            if isinstance(p, LandmarkPercept):
                axes[1].plot(k, rows["goal post"], "|", color="C0", ms=8)
            elif isinstance(p, LinePercept):
                row = "false line" if p.false_positive else "line"
                axes[1].plot(k, rows[row], "|", color="C1" if p.false_positive else "k", ms=8)
    axes[1].set_yticks(list(rows.values()), list(rows.keys()))
    axes[1].set_ylim(-0.6, 2.6)
    axes[1].set_ylabel("percept")
    axes[2].step(t, nc, where="mid", color="C2", label="consistent")
    axes[2].step(t, ni, where="mid", color="C3", label="inconsistent")
    axes[2].set_ylabel("percepts (count)")
    axes[2].set_xlabel("time (frame)")
    axes[2].legend(loc="upper right", framealpha=0.85, ncol=2)
    fig.tight_layout()
    return fig


# --------------------------------------------------------------------------- the package

def draw_layer_diagram(rows: Sequence[Sequence[str]], imports: Mapping[tuple[str, str], int],
                       captions: Mapping[str, str] | None = None) -> plt.Figure:
    """The package's layers: one box per part, the top row first, and an arrow from each part
    to each part it imports directly, as wide as the number of module imports along it.

    Parameters
    ----------
    rows : sequence of sequence of str
        The parts, row by row from the top (:func:`worldmodel.book.package_map.layer_rows`).
    imports : mapping of (str, str) to int
        ``(importing part, imported part)`` -> number of module imports, the arrows to draw
        (:func:`worldmodel.book.package_map.direct_imports`).
    captions : mapping of str to str, optional
        A second line for a part's box (e.g. the thesis chapter it holds).

    Returns
    -------
    matplotlib.figure.Figure
        The diagram (a drawing: its axes carry no quantity).
    """
    captions = dict(captions or {})
    n_rows = len(rows)
    fig, ax = plt.subplots(figsize=(7.0, 0.95 * n_rows + 0.2))
    ax.set_axis_off()
    ax.set_xlim(0.0, 1.0)
    ax.set_ylim(0.0, 1.0)
    boxes = {}
    for r, row in enumerate(rows):
        for c, part in enumerate(row):
            text = f"{part}\n{captions[part]}" if part in captions else part
            boxes[part] = ax.text((c + 0.5) / len(row), 1.0 - (r + 0.5) / n_rows, text,
                                  ha="center", va="center", fontsize=12, zorder=2,
                                  bbox=dict(boxstyle="round,pad=0.4", fc="white", ec="k",
                                            lw=1.0))
    biggest = max(imports.values(), default=1)
    half = 0.3 / n_rows                              # a box's half-height, axes units
    for (a, b), n in imports.items():
        if a in boxes and b in boxes:
            (xa, ya), (xb, yb) = boxes[a].get_position(), boxes[b].get_position()
            # an arrow that would cross a box of a row between bows outwards, around it
            past = any(abs(x - (xa + (xb - xa) * (ya - y) / (ya - yb))) < 0.15
                       for p, (x, y) in ((p, t.get_position()) for p, t in boxes.items())
                       if min(ya, yb) < y < max(ya, yb) and p not in (a, b))
            side = 1.0 if (xa + xb) / 2 > 0.5 else -1.0
            bend = 0.0 if not past else 0.5 * side * (1 if xb < xa else -1)
            ax.annotate("", xy=(xb, yb + half), xytext=(xa, ya - half), zorder=1,
                        arrowprops=dict(arrowstyle="-|>", color="0.3", mutation_scale=16,
                                        lw=0.8 + 2.2 * n / biggest, shrinkA=0, shrinkB=0,
                                        connectionstyle=f"arc3,rad={bend}"))
    return fig
