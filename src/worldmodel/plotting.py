"""Drawing helpers for the book's figures and widgets.

Every picture is computed from the package's own geometry (:mod:`worldmodel.camera`): the
helpers only decide how to draw. The chapters show the computation; these functions keep the
styling in one place.
"""

from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from numpy.typing import ArrayLike, NDArray

from .camera import Camera, HorizonError, pinhole_project

__all__ = [
    "ground_grid_polylines", "project_polyline", "draw_image_frame", "draw_camera_view",
    "draw_ground_view", "draw_frame_3d", "draw_pinhole_model", "draw_frames_and_horizon",
    "camera_explorer_figure",
]

Array = NDArray[np.float64]

SKY = "#dbe9f6"
GROUND = "#e3f1df"
HORIZON = "#d62728"
GRID = "#2a7f3f"


def ground_grid_polylines(x_range: tuple[float, float] = (0.0, 3000.0),
                          y_range: tuple[float, float] = (-1500.0, 1500.0),
                          spacing: float = 250.0, samples: int = 200) -> list[Array]:
    """Lines of a square grid on the ground z = 0, each sampled as an ``(samples, 3)`` polyline."""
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
    """Set up ``ax`` as the image: pixel axes (u right, v down), sky and ground shaded."""
    k = cam.intrinsics
    ax.set_xlim(0, k.width)
    ax.set_ylim(k.height, 0)
    ax.set_aspect("equal")
    ax.set_xlabel("u [px]")
    ax.set_ylabel("v [px]")
    ax.set_facecolor(GROUND)
    if sky:
        a, b, c = cam.horizon_line()
        uu, vv = np.meshgrid(np.linspace(0, k.width, 3), np.linspace(0, k.height, 3))
        ax.contourf(uu, vv, a * uu + b * vv + c, levels=[0, np.inf], colors=[SKY], zorder=0)


def draw_camera_view(ax: Axes, cam: Camera, *, grid: list[Array] | None = None,
                     pixel: tuple[float, float] | None = None, title: str | None = None) -> None:
    """The camera image of a ground grid with the horizon line, optionally a marked pixel."""
    draw_image_frame(ax, cam)
    for line in grid if grid is not None else ground_grid_polylines():
        px = project_polyline(cam, line)
        ax.plot(px[:, 0], px[:, 1], color=GRID, lw=0.8)
    seg = cam.horizon_segment()
    if seg is not None:
        ax.plot(seg[:, 0], seg[:, 1], color=HORIZON, lw=2, label="horizon line")
        ax.legend(loc="lower right", fontsize="small")
    if pixel is not None:
        ax.plot(*pixel, marker="x", color="k", ms=10, mew=2)
    if title:
        ax.set_title(title)


def draw_ground_view(ax: Axes, cam: Camera, *, pixel: tuple[float, float] | None = None,
                     extent: float = 3000.0) -> str:
    """Top view of the ground: robot, the camera's field of view on the ground, a pixel's ground point.

    Returns a one-line description of the pixel's ground point (or why there is none).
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
        except HorizonError:
            text = f"pixel ({pixel[0]:.0f}, {pixel[1]:.0f}) is on or above the horizon: no ground point"
        ax.set_title(text, fontsize="small")
    ax.legend(loc="upper right", fontsize="small")
    return text


def draw_frame_3d(ax: Axes, origin: ArrayLike, rotation: ArrayLike, length: float,
                  names: tuple[str, str, str], colors: tuple[str, str, str] = ("C3", "C2", "C0"),
                  **kw: float) -> None:
    """Three arrows for the axes of a frame (columns of ``rotation``) at ``origin``."""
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
    (:func:`worldmodel.camera.pinhole_project`).
    """
    p = np.asarray(point, dtype=float)
    p_img = pinhole_project(p, f)
    w, h = size
    fig = plt.figure(figsize=(10, 4.2))
    ax0 = fig.add_subplot(1, 2, 1)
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
    ax0.set_title("image plane, seen from behind the camera")

    ax = fig.add_subplot(1, 2, 2, projection="3d")
    draw_frame_3d(ax, (0, 0, 0), np.eye(3), 0.35, ("$x_C$", "$y_C$", "$z_C$"))
    corners = np.array([[f, w / 2, h / 2], [f, -w / 2, h / 2], [f, -w / 2, -h / 2],
                        [f, w / 2, -h / 2], [f, w / 2, h / 2]])
    ax.plot(*corners.T, color="k", lw=1)
    ax.plot([0, p[0]], [0, p[1]], [0, p[2]], color="C1", ls="--", lw=1)
    ax.scatter(*p, color="C1")
    ax.text(*p, "  $p$", color="C1")
    ax.scatter(*p_img, color="C1")
    ax.text(*p_img, " $p_I$", color="C1")
    ax.scatter(f, 0, 0, color="k")
    ax.text(f, 0, -0.06, "$C_I$")
    ax.scatter(0, 0, 0, color="k")
    ax.text(0, 0, -0.08, "$C$")
    ax.plot([0, f], [0, 0], [0, 0], color="k", lw=0.8)
    ax.text(f / 2, 0, 0.02, "$f$")
    ax.set_xlim(0, 1.05)
    ax.set_ylim(-0.5, 0.5)
    ax.set_zlim(-0.4, 0.4)
    ax.set_box_aspect((1.05, 1.0, 0.8))
    ax.view_init(elev=18, azim=-130)
    ax.set_axis_off()
    ax.set_title("central projection at C, (2.1)")
    fig.tight_layout()
    return fig


def draw_frames_and_horizon(cam: Camera, *, axis_length: float = 150.0) -> plt.Figure:
    """Figure 2.3: robot and camera frames with the horizon plane (left), and the image (right)."""
    fig = plt.figure(figsize=(11, 4.6))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    o = cam.pose.omega
    draw_frame_3d(ax, (0, 0, 0), np.eye(3), axis_length, ("$x_R$", "$y_R$", "$z_R$"))
    draw_frame_3d(ax, o, cam.rotation, axis_length, ("$x_C$", "$y_C$", "$z_C$"))
    ax.plot([0, o[0]], [0, o[1]], [0, o[2]], color="0.5", ls=":")
    # ground grid and horizon plane patch
    s = np.linspace(-100, 700, 5)
    gx, gy = np.meshgrid(s, np.linspace(-300, 300, 5))
    ax.plot_surface(gx, gy, np.zeros_like(gx), color=GROUND, alpha=0.5, edgecolor=GRID, lw=0.3)
    ax.plot_surface(gx, gy, np.full_like(gx, o[2]), color=HORIZON, alpha=0.12, edgecolor="none")
    ax.text(700, 300, o[2], "horizon plane $H$ (2.2)", color=HORIZON)
    # the optical axis down to the ground, and the field of view's central ray
    try:
        g = cam.ground_point(np.array([cam.intrinsics.cx, cam.intrinsics.cy]))
        ax.plot(*np.column_stack([o, g]), color="C1", lw=1.2)
        ax.scatter(*g, color="C1")
    except HorizonError:
        pass
    ax.set_xlim(-100, 700)
    ax.set_ylim(-300, 300)
    ax.set_zlim(0, max(300.0, o[2] * 1.4))
    ax.set_box_aspect((800, 600, max(300.0, o[2] * 1.4)))
    ax.view_init(elev=16, azim=-120)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_zlabel("z [mm]")
    ax.set_title("robot frame R, camera frame C")
    ax2 = fig.add_subplot(1, 2, 2)
    draw_camera_view(ax2, cam, title="camera image: ground grid and horizon line")
    fig.tight_layout()
    return fig


def camera_explorer_figure(cam: Camera, pixel: tuple[float, float]) -> plt.Figure:
    """The explorer of §2.1: the image of a ground grid and the horizon, and a pixel's ground point."""
    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(11, 4.2),
                                   gridspec_kw={"width_ratios": [1.1, 1.0]})
    draw_camera_view(ax0, cam, pixel=pixel,
                     title=(f"h = {cam.pose.height:.0f} mm, tilt = {math.degrees(cam.pose.tilt):.1f}°, "
                            f"roll = {math.degrees(cam.pose.roll):.1f}°"))
    draw_ground_view(ax1, cam, pixel=pixel)
    fig.tight_layout()
    return fig
