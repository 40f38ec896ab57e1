"""Tests of worldmodel.vision.render: the synthetic camera images of §2.4 and their ground truth.

Independent references: every pixel's viewing ray is built here from OpenCV's pinhole
convention (``K^-1 (u, v, 1)`` turned into the robot frame) and intersected with the ground
plane or the ball by plain geometry, sub-sampled 4 x 4 per pixel -- so the expected coverage of
every pixel is known without the renderer's polygons, clipping or ellipses; ground-truth pixels
are compared with ``cv2.projectPoints`` (tests/unit/_refs.py). Images are drawn without noise
unless the noise is what is tested.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from worldmodel.vision import render, robots
from worldmodel.vision.camera import Camera, CameraIntrinsics, CameraPose
from worldmodel.core.field import AIBO_2005, SPL_2010
from worldmodel.core.geometry import Pose2D

from ._refs import C_CV, cv_project

AIBO = robots.AIBO_ERS7
NAO = robots.NAO_V3
WHITE = np.array(render.COLOURS["white"], float)
ORANGE = np.array(render.COLOURS["orange"], float)


def rays(camera: Camera, sub: int = 4) -> np.ndarray:
    """Unit viewing rays (robot frame) of a sub x sub grid inside every pixel:
    shape (height, width, sub*sub, 3), from OpenCV's convention d_cv = K^-1 (u, v, 1)."""
    k = camera.intrinsics
    off = (np.arange(sub) + 0.5) / sub
    u = (np.arange(k.width)[:, None] + off[None, :]).reshape(-1)
    v = (np.arange(k.height)[:, None] + off[None, :]).reshape(-1)
    U, V = np.meshgrid(u, v)
    d_cv = np.stack([(U - k.cx) / k.fx, (V - k.cy) / k.fy, np.ones_like(U)], axis=-1)
    r_cv = C_CV @ camera.rotation.T                       # robot -> OpenCV camera
    d = d_cv @ r_cv                                        # = (r_cv^T d_cv) per row
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    d = d.reshape(k.height, sub, k.width, sub, 3).transpose(0, 2, 1, 3, 4)
    return d.reshape(k.height, k.width, sub * sub, 3)


def strip_coverage(camera: Camera, strip: render.Strip) -> np.ndarray:
    """Expected fraction of every pixel covered by the strip (rays hitting the ground in it)."""
    d = rays(camera)
    w = camera.pose.omega
    down = d[..., 2] < -1e-12
    t = np.where(down, -w[2] / np.where(down, d[..., 2], -1.0), np.nan)
    g = w[:2] + t[..., None] * d[..., :2]
    a, b = np.array(strip.start), np.array(strip.end)
    e = (b - a) / np.linalg.norm(b - a)
    n = np.array([-e[1], e[0]])
    along = (g - a) @ e
    across = (g - a) @ n
    half = strip.width / 2
    inside = down & (along >= -half) & (along <= np.linalg.norm(b - a) + half) & \
        (np.abs(across) <= half)
    return inside.mean(axis=-1)


def ball_coverage(camera: Camera, centre: np.ndarray, r: float) -> np.ndarray:
    """Expected fraction of every pixel covered by a sphere (rays passing within r of its
    centre, in front of the optical centre)."""
    d = rays(camera)
    c = centre - camera.pose.omega
    t = d @ c
    miss2 = c @ c - t * t
    return ((t > 0) & (miss2 <= r * r)).mean(axis=-1)


def coverage(cam: Camera, scene: render.Scene, colour: np.ndarray, **kw) -> np.ndarray:
    """The fraction of each pixel that the scene's object covers, read off the image: the red
    channel mixes linearly between the empty scene's image and the object's colour."""
    img = render.render(cam, scene, rng=np.random.default_rng(0), noise=0.0, **kw).image
    empty = render.render(cam, render.Scene(), rng=np.random.default_rng(0), noise=0.0,
                          **kw).image
    bg = empty[..., 0].astype(float)
    return (img[..., 0].astype(float) - bg) / (colour[0] - bg)


def test_render_strip_matches_independent_ray_casting_eq_2_14():
    """eq-2-14, eq-2-1: a white strip on the floor -- one end behind the camera, so the near-
    plane clipping is exercised -- covers exactly the pixels whose rays meet the ground inside
    it: per pixel within 0.3 of the ray-cast coverage (4 x 4 rays; the drawing places edges to
    1/8 px at supersample 4), on average within 0.01,
    total area within 1 %. Cameras: the Aibo level and tilted, rolled and panned."""
    strip = render.Strip((-2000.0, 150.0), (3000.0, -300.0), width=60.0)
    scene = render.Scene(strips=(strip,))
    for pose in (CameraPose(150.0, tilt=0.3), CameraPose(150.0, tilt=0.6, roll=0.2, pan=0.1),
                 CameraPose(300.0, tilt=1.1, roll=-0.3, pan=-0.4, x=30.0, y=-20.0)):
        cam = Camera(AIBO.intrinsics(), pose)
        got = coverage(cam, scene, WHITE, supersample=4)
        want = strip_coverage(cam, strip)
        assert want.sum() > 50                        # the strip is in view
        assert np.max(np.abs(got - want)) < 0.3     # edges: 1/8 px, 4 x 4 rays
        assert np.mean(np.abs(got - want)) < 0.01
        assert got.sum() == pytest.approx(want.sum(), rel=0.01)


def test_render_ball_is_the_sphere_silhouette_eq_2_17():
    """eq-2-17: the ball covers the pixels whose rays pass within rho of its centre -- off the
    optical axis (an ellipse), and beside the camera with its centre nearly in the image plane
    (a wide-angle camera; the silhouette reaches infinity, the conic is no ellipse: the
    per-pixel conic test) -- per pixel within 0.25, area within 1 %; a ball behind the camera
    draws nothing."""
    aibo = Camera(AIBO.intrinsics(), CameraPose(150.0, tilt=0.25, roll=0.1))
    wide = Camera(CameraIntrinsics(208, 160, 60.0, 60.0, 104.0, 80.0), CameraPose(60.0))
    for cam, centre in ((aibo, [700.0, 250.0, 45.0]), (aibo, [400.0, -150.0, 45.0]),
                        (wide, [40.0, 90.0, 45.0])):
        c = np.array(centre)
        scene = render.Scene(balls=(render.Ball(c[0], c[1], 45.0),))
        got = coverage(cam, scene, ORANGE, supersample=4)
        want = ball_coverage(cam, c, 45.0)
        assert want.sum() > 20
        assert np.max(np.abs(got - want)) < 0.25
        assert got.sum() == pytest.approx(want.sum(), rel=0.01)
    behind = render.Scene(balls=(render.Ball(-500.0, 0.0, 45.0),))
    img = render.render(aibo, behind, rng=np.random.default_rng(0), noise=0.0).image
    assert not np.any(np.all(img == render.COLOURS["orange"], axis=-1))


def test_ball_truth_is_its_projection_and_angles():
    """eq-2-17, eq-2-1: the ball's truth -- the centre pixel equals cv2.projectPoints of its
    centre, alpha = asin(rho/q), gamma the centre's elevation above the optical axis; the
    silhouette's centroid (from the drawn pixels) is the ellipse centre within 0.05 px."""
    cam = Camera(AIBO.intrinsics(), CameraPose(150.0, tilt=0.2, roll=0.05))
    c = np.array([800.0, -200.0, 45.0])
    shot = render.render(cam, render.Scene(balls=(render.Ball(c[0], c[1], 45.0),)),
                         rng=np.random.default_rng(0), noise=0.0, supersample=4)
    bt = shot.truth.balls[0]
    np.testing.assert_allclose(bt.centre, cv_project(cam, c)[0], atol=1e-9)
    q = np.linalg.norm(c - cam.pose.omega)
    assert bt.alpha == pytest.approx(math.asin(45.0 / q), rel=1e-12)
    pc = (c - cam.pose.omega) @ cam.rotation
    assert bt.gamma == pytest.approx(math.atan2(pc[2], pc[0]), abs=1e-12)
    assert bt.distance == pytest.approx(math.hypot(800.0, 200.0))
    cover = coverage(cam, render.Scene(balls=(render.Ball(c[0], c[1], 45.0),)), ORANGE,
                     supersample=4)
    rows, cols = np.indices(cover.shape)
    centroid = np.array([(cover * (cols + 0.5)).sum(), (cover * (rows + 0.5)).sum()]) / cover.sum()
    np.testing.assert_allclose(centroid, bt.ellipse_centre, atol=0.05)
    assert bt.in_image and bt.radius == pytest.approx(math.sqrt(bt.axes[0] * bt.axes[1]))


def test_post_corner_and_grid_truth_match_opencv_projection_fig_2_14():
    """fig-2-14, eq-2-8: the post tops and feet, the field's corners and the grid's vertices
    of the ground truth are cv2.projectPoints of the scene's points in the robot frame."""
    scene = dataclasses.replace(
        render.Scene.from_field(AIBO_2005, goal_height=300.0, post_width=50.0),
        grids=(render.Grid(-350.0, 400.0, nx=3, ny=4, heading=math.pi),))
    pose = Pose2D(100.0, -50.0, math.pi - 0.1)
    cam = Camera(AIBO.intrinsics(), CameraPose(150.0, tilt=0.14, roll=0.04, pan=0.05))
    t = render.render(cam, scene, rng=np.random.default_rng(0), pose=pose, noise=0.0).truth
    inv = pose.inverse()
    blue = [p for p in t.posts if p.colour == "blue"]
    for p, (gx, gy) in zip(blue, [(-2700.0, -400.0), (-2700.0, 400.0)]):
        g = inv @ np.array([gx, gy])
        np.testing.assert_allclose(p.ground, g, atol=1e-9)
        np.testing.assert_allclose(p.top, cv_project(cam, [g[0], g[1], 300.0])[0], atol=1e-8)
        np.testing.assert_allclose(p.foot, cv_project(cam, [g[0], g[1], 0.0])[0], atol=1e-8)
        assert p.in_image
    for c in t.corners:
        if c.pixel is not None:
            np.testing.assert_allclose(c.pixel, cv_project(cam, [*c.ground, 0.0])[0], atol=1e-8)
    verts = [v for v in t.grid_vertices[0] if v.in_image]
    assert len(verts) >= 10
    for v in verts:
        np.testing.assert_allclose(v.pixel, cv_project(cam, [*v.ground, 0.0])[0], atol=1e-8)


def test_field_corners_are_the_l_corners_of_the_lines():
    """The SPL field has 8 L-shaped corners of its lines: the field's four and the penalty
    areas' front corners (the T junctions and the centre circle's chords are no corners)."""
    scene = render.Scene.from_field(SPL_2010)
    t = render.render(NAO.camera(tilt=0.3), scene, rng=np.random.default_rng(0), noise=0.0,
                      pose=Pose2D(0.0, 0.0, 0.0)).truth
    got = sorted((round(c.ground[0]), round(c.ground[1])) for c in t.corners)
    want = sorted((sx * x, sy * y) for x, y in ((3000, 2000), (2400, 1100))
                  for sx in (-1, 1) for sy in (-1, 1))
    assert got == want


def test_render_above_the_horizon_is_the_wall_eq_2_2():
    """eq-2-2: the ground ends at the camera's horizon line: for a rolled camera every pixel
    more than 1.5 px on the sky side of the line is the wall's colour, every pixel more than
    1.5 px below it is not (ground: floor and carpet)."""
    cam = Camera(AIBO.intrinsics(), CameraPose(150.0, tilt=0.05, roll=0.3))
    scene = render.Scene.from_field(AIBO_2005, goal_height=300.0)
    scene = dataclasses.replace(scene, goals=())
    shot = render.render(cam, scene, rng=np.random.default_rng(0), noise=0.0)
    a, b, c = cam.horizon_line()
    rows, cols = np.indices(shot.image.shape[:2])
    s = a * (cols + 0.5) + b * (rows + 0.5) + c
    wall = np.all(shot.image == render.COLOURS["wall"], axis=-1)
    assert np.all(wall[s > 1.5]) and not np.any(wall[s < -1.5])
    assert (s > 1.5).sum() > 1000 and (s < -1.5).sum() > 1000
    np.testing.assert_allclose(shot.truth.horizon, (a, b, c))


def test_render_noise_is_gaussian_and_seeded():
    """Sensor noise: in a flat region the pixel values scatter with the requested standard
    deviation (within 5 %) about the noise-free value; the same seed gives the same image, a
    different seed a different one."""
    cam = Camera(AIBO.intrinsics(), CameraPose(150.0, tilt=1.2))     # floor only
    scene = render.Scene()
    a = render.render(cam, scene, rng=np.random.default_rng(5), noise=8.0).image
    b = render.render(cam, scene, rng=np.random.default_rng(5), noise=8.0).image
    c = render.render(cam, scene, rng=np.random.default_rng(6), noise=8.0).image
    clean = render.render(cam, scene, rng=np.random.default_rng(5), noise=0.0).image
    np.testing.assert_array_equal(a, b)
    assert np.any(a != c)
    dev = a.astype(float) - clean.astype(float)
    assert np.std(dev) == pytest.approx(8.0, rel=0.05)
    assert abs(np.mean(dev)) < 0.1


def test_render_motion_blur_smears_along_its_direction():
    """Motion blur: a vertical line blur of L = 8 px is a box of length L along v (splatted
    bilinearly, a 1 px tent), which adds L^2/12 + 1/6 to the variance of the ball's image
    along v (within 3 %), nothing along u, and keeps its total amount of orange (1 %)."""
    cam = Camera(AIBO.intrinsics(), CameraPose(150.0, tilt=0.3))
    scene = render.Scene(balls=(render.Ball(500.0, 0.0, 45.0),))
    sharp, blurred = (coverage(cam, scene, ORANGE, blur=bl, blur_angle=math.pi / 2)
                      for bl in (0.0, 8.0))

    def variance(cv, axis):
        prof = cv.sum(axis=axis)
        x = np.arange(len(prof)) + 0.5
        m = (prof * x).sum() / prof.sum()
        return (prof * (x - m) ** 2).sum() / prof.sum()

    assert variance(blurred, 1) - variance(sharp, 1) == pytest.approx(64 / 12 + 1 / 6,
                                                                      rel=0.03)
    assert abs(variance(blurred, 0) - variance(sharp, 0)) < 0.05
    assert blurred.sum() == pytest.approx(sharp.sum(), rel=0.01)


def test_scene_from_field_and_validation():
    """Scene.from_field takes the field's lines, carpet and goals; bad input is a ValueError
    naming the argument."""
    scene = render.Scene.from_field(SPL_2010)
    assert len(scene.strips) == len(SPL_2010.lines)
    assert [g.x for g in scene.goals] == [-3000.0, 3000.0]
    assert [g.colour for g in scene.goals] == ["blue", "yellow"]
    assert scene.goals[0].height == 800.0
    with pytest.raises(ValueError, match="goal_height"):
        render.Scene.from_field(AIBO_2005)
    cam = AIBO.camera(tilt=0.2)
    with pytest.raises(ValueError, match="rng"):
        render.render(cam, scene, rng=7)
    with pytest.raises(ValueError, match="noise"):
        render.render(cam, scene, rng=np.random.default_rng(0), noise=-1.0)
    with pytest.raises(ValueError, match="supersample"):
        render.render(cam, scene, rng=np.random.default_rng(0), supersample=9)
    with pytest.raises(ValueError, match="post_width"):
        render.Goal(0.0, 0.0, 100.0, 300.0, post_width=200.0)
    with pytest.raises(ValueError, match="start and end"):
        render.Strip((1.0, 2.0), (1.0, 2.0))


def test_robot_foot_truth_is_the_facing_edge_midpoint_fig_2_16():
    """fig-2-16: another robot's foot point is the midpoint of the bottom edge of its side
    facing the observer, and its pixel is that point's cv2.projectPoints."""
    cam = Camera(AIBO.intrinsics(), CameraPose(150.0, tilt=0.1))
    rb = render.Robot(1500.0, 200.0, heading=0.0, length=300.0, width=180.0)
    t = render.render(cam, render.Scene(robots=(rb,)), rng=np.random.default_rng(0),
                      noise=0.0).truth
    np.testing.assert_allclose(t.robots[0].foot, (1350.0, 200.0))
    assert t.robots[0].distance == pytest.approx(math.hypot(1350.0, 200.0))
    np.testing.assert_allclose(t.robots[0].pixel, cv_project(cam, [1350.0, 200.0, 0.0])[0],
                               atol=1e-8)
