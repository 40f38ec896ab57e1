"""Tests of worldmodel.vision.detection: the OpenCV detectors against the renderer's ground truth.

Every detector reads only the image; the expected values are the scene's geometry -- the
ground truth of :mod:`worldmodel.vision.render`, itself checked against ray casting and
``cv2.projectPoints`` in test_render.py -- or, for pixels, ``cv2.projectPoints`` here. The
error bounds (pixels, at the robots' resolutions, with the sensor noise of the book's
experiments) are stated once below and hold over several seeds and poses.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from worldmodel.vision import detection, measurements
from worldmodel.vision import reference, render, robots
from worldmodel.vision.camera import Camera, CameraPose
from worldmodel.core.exceptions import NotDetectedError
from worldmodel.core.field import AIBO_2005, SPL_2010
from worldmodel.core.geometry import Pose2D

from ._refs import cv_project

AIBO = robots.AIBO_ERS7
K_AIBO = AIBO.intrinsics()
K_HUM = robots.A_SERIES.intrinsics(fov_h_deg=60.0, fov_v_deg=46.8)
NAO = robots.NAO_V3
RHO = 45.0
NOISE = 6.0

# the stated bounds (px)
BALL_CENTRE_PX = 0.3       # ellipse centre
BALL_RADIUS_PX = 0.25      # radius sqrt(a b)
LINE_PX = 0.6              # detected centreline's ends from the true centreline, or 2 %
                           # of the line's image thickness if more (the edges' fit)
CORNER_PX = 0.6
GRID_MEDIAN_PX, GRID_MAX_PX = 0.5, 1.5
POST_TOP_PX = 0.8          # top: on the axis extended through the crossbar
POST_FOOT_PX = 0.5
ROBOT_FOOT_PX = 0.8

AIBO_FIELD = render.Scene.from_field(AIBO_2005, goal_height=300.0, post_width=50.0)
CENTRE = Pose2D(0.0, 0.0, math.pi)


def random_ball_views(rng, k, n, height, dmin, dmax):
    """n (camera, scene) pairs: a ball at a random distance and bearing, in the image."""
    out = []
    while len(out) < n:
        d = rng.uniform(dmin, dmax)
        az = rng.uniform(-0.35, 0.35) * k.fov_h
        x, y = d * math.cos(az), d * math.sin(az)
        depression = math.atan2(height - RHO, d)
        cam = Camera(k, CameraPose(height, tilt=depression + rng.uniform(-0.1, 0.1),
                                   roll=rng.uniform(-0.1, 0.1)))
        scene = dataclasses.replace(render.Scene.from_field(SPL_2010),
                                    balls=(render.Ball(x, y, RHO),), goals=())
        out.append((cam, scene))
    return out


@pytest.mark.parametrize("k, height, dmin, dmax", [(K_AIBO, 150.0, 350.0, 1800.0),
                                                   (K_HUM, 500.0, 300.0, 2000.0)],
                         ids=["aibo", "humanoid"])
def test_ball_centre_and_radius_eq_2_17(k, height, dmin, dmax):
    """eq-2-17: over 15 random views per robot (seeded), with noise of 6 grey levels and with
    and without 3 px of vertical motion blur, the detected ball's centre is within 0.3 px of
    the drawn silhouette's centre and its radius within 0.25 px."""
    rng = np.random.default_rng(21)
    for i, (cam, scene) in enumerate(random_ball_views(rng, k, 15, height, dmin, dmax)):
        shot = render.render(cam, scene, rng=rng, noise=NOISE, blur=3.0 * (i % 2),
                             pose=Pose2D(0.0, 0.0, 0.0))
        bt = shot.truth.balls[0]
        if not bt.in_image:
            continue
        det = detection.detect_ball(shot.image)
        assert math.dist(det.centre, bt.ellipse_centre) < BALL_CENTRE_PX
        assert abs(det.radius - bt.radius) < BALL_RADIUS_PX


def test_ball_measurement_inverts_the_sphere_eq_2_17_eq_2_18():
    """eq-2-17, eq-2-18: the angular radius and the centre's elevation computed from the
    detected ellipse match the sphere's geometry -- alpha = asin(rho / |C|) and gamma =
    atan2(z_C, x_C) of the centre C in camera coordinates -- to within the pixel bounds
    (0.25 px in alpha, 0.3 px in gamma, over the focal length), also for balls far off the
    optical axis (where the silhouette is an ellipse, not a circle); and tilt_from_ball
    (2.18) with them gives the camera's tilt to within 0.5 deg."""
    rng = np.random.default_rng(22)
    for cam, scene in random_ball_views(rng, K_AIBO, 12, 150.0, 400.0, 1200.0):
        shot = render.render(cam, scene, rng=rng, noise=NOISE)
        if not shot.truth.balls[0].in_image:
            continue
        obs = measurements.ball_measurement(K_AIBO, detection.detect_ball(shot.image))
        b = scene.balls[0]
        c = np.array([b.x, b.y, RHO]) - cam.pose.omega
        pc = c @ cam.rotation
        assert abs(obs.alpha - math.asin(RHO / np.linalg.norm(c))) < BALL_RADIUS_PX / K_AIBO.fx
        assert abs(obs.gamma - math.atan2(pc[2], pc[0])) < BALL_CENTRE_PX / K_AIBO.fy
        if abs(cam.pose.roll) < 0.02 and abs(obs.x) < 0.05:       # the 2D model holds
            tilt = reference.tilt_from_ball(obs.alpha, obs.gamma, 150.0, RHO)
            assert abs(tilt - cam.pose.tilt) < math.radians(0.5)


def test_ball_not_seen_raises():
    """A ball behind the robot, or too small, is not detected: NotDetectedError."""
    cam = AIBO.camera(tilt=0.3)
    for ball, mp in ((render.Ball(-800.0, 0.0), 6), (render.Ball(600.0, 0.0), 10_000)):
        shot = render.render(cam, render.Scene(balls=(ball,)), rng=np.random.default_rng(0))
        with pytest.raises(NotDetectedError, match="ball"):
            detection.detect_ball(shot.image, min_pixels=mp)


def test_size_and_bearing_distance_by_hand_eq_2_17_eq_2_14():
    """eq-2-17: the size-based distance is sqrt(q^2 - (h - rho)^2) with q = rho / sin(alpha);
    eq-2-14: the bearing-based one of a ground point's pixel (cv2.projectPoints) is that
    point's distance, and of the ball centre's pixel with the plane at rho the ball's."""
    q = 45.0 / math.sin(0.05)
    assert measurements.size_distance(0.05, 150.0, 45.0) == pytest.approx(math.sqrt(q * q - 105.0 ** 2))
    cam = Camera(K_AIBO, CameraPose(150.0, tilt=0.2, roll=0.05, x=10.0))
    g = np.array([900.0, -120.0, 0.0])
    assert measurements.bearing_distance(cam, cv_project(cam, g)[0]) == pytest.approx(
        math.hypot(900.0, -120.0), rel=1e-9)
    c = np.array([700.0, 60.0, 45.0])
    assert measurements.bearing_distance(cam, cv_project(cam, c)[0], 45.0) == pytest.approx(
        math.hypot(700.0, 60.0), rel=1e-9)


def visible_length(cam: Camera, a, b) -> float:
    """How long (px) the image of the ground segment a-b is inside the image."""
    t = np.linspace(0.0, 1.0, 400)[:, None]
    pts = np.column_stack([np.array(a) + t * (np.array(b) - np.array(a)), np.zeros(400)])
    front = (pts - cam.pose.omega) @ cam.rotation[:, 0] > 50.0
    if front.sum() < 2:
        return 0.0
    px = cv_project(cam, pts[front])
    k = cam.intrinsics
    inside = (px[:, 0] > 2) & (px[:, 0] < k.width - 2) & (px[:, 1] > 2) & (px[:, 1] < k.height - 2)
    if inside.sum() < 2:
        return 0.0
    return float(np.linalg.norm(px[inside][-1] - px[inside][0]))


def test_lines_are_the_field_lines_centrelines():
    """Over 8 views of the SPL field (its straight lines, a Nao camera at random poses,
    noise of 6 grey levels), every field line seen over at least 60 px is detected -- the
    ends of a detected centreline within 0.6 px of the true centreline (2 % of its thickness
    for lines more than 30 px thick), its direction within
    0.5 deg -- and every detected line of 30 px or more lies on a true one (1.5 px)."""
    straight = render.Scene(strips=tuple(render.Strip(tuple(ln.endpoints[0]),
                                                      tuple(ln.endpoints[1]), 50.0)
                                         for ln in SPL_2010.lines if ln.kind == "straight"))
    rng = np.random.default_rng(23)
    checked = 0
    for _ in range(8):
        pose = Pose2D(rng.uniform(-2500, 2500), rng.uniform(-1500, 1500), rng.uniform(-3, 3))
        cam = Camera(NAO.intrinsics(), CameraPose(460.0, tilt=rng.uniform(0.3, 0.7),
                                                  roll=rng.uniform(-0.08, 0.08)))
        shot = render.render(cam, straight, rng=rng, pose=pose, noise=NOISE)
        try:
            found = detection.detect_lines(shot.image)
        except NotDetectedError:
            found = ()
        truth = [lt for lt in shot.truth.lines if lt.line is not None]
        for lt in truth:
            if visible_length(cam, lt.start, lt.end) < 60:
                continue
            n = np.array(lt.line[:2])
            best = min(found, key=lambda d: np.max(np.abs(d.endpoints @ n + lt.line[2])))
            bound = max(LINE_PX, 0.02 * best.thickness)
            assert np.max(np.abs(best.endpoints @ n + lt.line[2])) < bound
            assert abs(float(np.dot(best.line[:2], n))) > math.cos(math.radians(0.5))
            checked += 1
        for d in found:
            if d.length >= 30:
                assert min(np.max(np.abs(d.endpoints @ np.array(lt.line[:2]) + lt.line[2]))
                           for lt in truth) < 1.5
    assert checked >= 8


def corner_view(rng, inside: bool):
    corner = np.array([-2700.0, 2000.0])
    dist = rng.uniform(350, 700)
    bis = np.array([1.0, -1.0]) / math.sqrt(2) * (1 if inside else -1)
    at = corner + bis * dist
    heading = math.atan2(*(corner - at)[::-1]) + rng.uniform(-0.25, 0.25)
    depression = math.atan2(150.0, dist)
    cam = Camera(K_AIBO, CameraPose(150.0, tilt=depression + rng.uniform(-0.12, 0.12),
                                    roll=rng.uniform(-0.07, 0.07)))
    return cam, Pose2D(at[0], at[1], heading)


@pytest.mark.parametrize("inside", [True, False], ids=["inside", "outside"])
def test_corner_of_field_lines_eq_2_19_eq_2_27(inside):
    """eq-2-19, eq-2-27: the Aibo looking at a field corner from inside or outside (10 random
    views each): the detected L corner is within 0.6 px of the true corner (the one within
    1 m, well inside the image), and the tilt from
    the detected corner ((2.27), tilt_from_corner, with the true height and roll) is the
    camera's to within 0.5 deg."""
    rng = np.random.default_rng(24 + inside)
    for _ in range(10):
        cam, pose = corner_view(rng, inside)
        shot = render.render(cam, AIBO_FIELD, rng=rng, pose=pose, noise=NOISE)
        k = cam.intrinsics
        near = [c for c in shot.truth.corners if c.in_image and math.hypot(*c.ground) < 1000
                and 8 < c.pixel[0] < k.width - 8 and 8 < c.pixel[1] < k.height - 8]
        if not near:
            continue
        corners = [c for c in detection.detect_corners(shot.image) if c.kind == "L"]
        gt = near[0]
        best = min(corners, key=lambda c: math.dist(c.point, gt.pixel))
        assert math.dist(best.point, gt.pixel) < CORNER_PX
        t = cam.pose.tilt
        tilt = reference.tilt_from_corner(k, best.pixels, 150.0, tilt0=t, roll=cam.pose.roll,
                                          bracket=(t - 0.2, t + 0.2))
        assert abs(tilt - t) < math.radians(0.5)


def test_lines_not_seen_raise():
    """A camera that sees only the wall (looking up) finds no lines, corners or grid."""
    cam = AIBO.camera(tilt=-0.8)
    shot = render.render(cam, AIBO_FIELD, rng=np.random.default_rng(0), pose=CENTRE)
    for f in (detection.detect_lines, detection.detect_corners, detection.detect_grid):
        with pytest.raises(NotDetectedError):
            f(shot.image)


def test_grid_crossings_fig_2_14():
    """fig-2-14: the calibration grid before the Aibo (6 views, walking-like tilts and
    rolls): the detected crossings lie within 0.5 px (median) and 1.5 px (each) of the true
    vertices, and the detected grid is ordered as the true one (neighbours along a detected
    line are vertices of one true line)."""
    grid = render.Grid(-350.0, 400.0, nx=3, ny=4, heading=math.pi)
    scene = dataclasses.replace(AIBO_FIELD, grids=(grid,))
    rng = np.random.default_rng(25)
    errors = []
    for _ in range(6):
        cam = Camera(K_AIBO, CameraPose(150.0, tilt=math.radians(8 + rng.uniform(-3, 3)),
                                        roll=math.radians(rng.uniform(-3, 3))))
        shot = render.render(cam, scene, rng=rng, pose=CENTRE, noise=NOISE)
        g = detection.detect_grid(shot.image)
        truth = [(i, v) for i, v in enumerate(shot.truth.grid_vertices[0]) if v.pixel]
        gt = np.array([v.pixel for _, v in truth])
        index = {}
        for a, b in zip(*np.nonzero(g.valid)):
            p = g.vertices[a, b]
            if not (3 < p[0] < K_AIBO.width - 3 and 3 < p[1] < K_AIBO.height - 3):
                continue
            k = int(np.argmin(np.linalg.norm(gt - p, axis=1)))
            errors.append(float(np.linalg.norm(gt[k] - p)))
            n = truth[k][0]
            index[(a, b)] = divmod(n, grid.ny + 1)
        # the detected grid's order is the true grid's: along a detected line, the true
        # vertices share one index and the other grows (or falls) monotonically
        for axis in (0, 1):
            for (a, b), (i, j) in index.items():
                nxt = (a + 1, b) if axis == 0 else (a, b + 1)
                if nxt in index:
                    i2, j2 = index[nxt]
                    assert (i2 == i) != (j2 == j)
    assert np.median(errors) < GRID_MEDIAN_PX and max(errors) < GRID_MAX_PX
    assert len(errors) >= 40


def test_posts_and_the_horizon_on_them_eq_2_28_fig_2_7():
    """eq-2-28, fig-2-7: the Aibo before the blue goal (8 views, tilts 2-12 deg, rolls of up
    to 5 deg, off the centre spot): both posts' feet are found within 0.5 px, their tops (on
    the axis extended through the crossbar) within 0.8 px; the
    horizon marked on them by the intercept theorem gives the tilt to within 0.15 deg and the
    roll (§2.2.4) to within 0.4 deg. No yellow post is seen: NotDetectedError."""
    rng = np.random.default_rng(26)
    for _ in range(8):
        cam = Camera(K_AIBO, CameraPose(150.0, tilt=math.radians(rng.uniform(2, 12)),
                                        roll=math.radians(rng.uniform(-5, 5))))
        pose = Pose2D(rng.uniform(-300, 300), rng.uniform(-300, 300),
                      math.pi + rng.uniform(-0.15, 0.15))
        shot = render.render(cam, AIBO_FIELD, rng=rng, pose=pose, noise=NOISE)
        truth = sorted((p for p in shot.truth.posts if p.colour == "blue"),
                       key=lambda p: p.foot[0])
        posts = detection.detect_posts(shot.image, "blue")
        assert len(posts) == 2 and all(p.in_image for p in truth)
        for d, t in zip(posts, truth):
            assert math.dist(d.top, t.top) < POST_TOP_PX
            assert math.dist(d.foot, t.foot) < POST_FOOT_PX
        hz = measurements.horizon_from_posts(K_AIBO, posts, 150.0, 300.0)
        assert abs(hz.tilt - cam.pose.tilt) < math.radians(0.15)
        assert abs(hz.roll - cam.pose.roll) < math.radians(0.4)
        with pytest.raises(NotDetectedError, match="yellow"):
            detection.detect_posts(shot.image, "yellow")


def test_robot_foot_point_fig_2_16():
    """fig-2-16: another robot facing the Aibo, 0.8-2.5 m away at bearings of up to 15 deg
    (10 views): its foot point is found within 0.8 px; with no robot in view,
    NotDetectedError."""
    rng = np.random.default_rng(27)
    for _ in range(10):
        d, az = rng.uniform(800, 2500), math.radians(rng.uniform(-15, 15))
        x, y = d * math.cos(az), d * math.sin(az)
        rb = render.Robot(x, y, heading=math.atan2(-y, -x))
        cam = Camera(K_AIBO, CameraPose(150.0, tilt=math.radians(rng.uniform(2, 10)),
                                        roll=math.radians(rng.uniform(-3, 3))))
        shot = render.render(cam, dataclasses.replace(AIBO_FIELD, robots=(rb,)), rng=rng,
                             pose=Pose2D(0.0, 0.0, 0.0), noise=NOISE)
        t = shot.truth.robots[0]
        assert t.in_image
        assert math.dist(detection.detect_robot(shot.image).foot, t.pixel) < ROBOT_FOOT_PX
    empty = render.render(AIBO.camera(tilt=0.2), AIBO_FIELD, rng=rng, pose=CENTRE)
    with pytest.raises(NotDetectedError, match="robot"):
        detection.detect_robot(empty.image)


def test_ground_image_with_the_true_camera_is_undistorted():
    """The image projected onto the ground with the true camera shows a white strip where
    it lies on the ground and the carpet beside it; points not in view are white (255)."""
    strip = render.Strip((600.0, -400.0), (600.0, 400.0), 60.0)
    scene = render.Scene(strips=(strip,), carpet=((-5000, -5000), (5000, -5000),
                                                  (5000, 5000), (-5000, 5000)))
    cam = AIBO.camera(tilt=0.35, roll=0.05)
    shot = render.render(cam, scene, rng=np.random.default_rng(0), noise=0.0)
    g = detection.ground_image(shot.image, cam, (300.0, 900.0), (-300.0, 300.0), step=10.0)
    row = lambda x: int(round((900.0 - x) / 10.0))            # noqa: E731
    col = lambda y: int(round((300.0 - y) / 10.0))            # noqa: E731
    np.testing.assert_array_equal(g[row(600.0), col(0.0)], render.COLOURS["white"])
    np.testing.assert_allclose(g[row(450.0), col(0.0)], render.COLOURS["carpet"], atol=1)
    far = detection.ground_image(shot.image, cam, (-900.0, -300.0), (-300.0, 300.0), step=50.0)
    assert np.all(far == 255)                                 # behind the camera


def test_detectors_refuse_what_is_no_image():
    """Not an RGB uint8 image: a ValueError naming ``image``."""
    for bad in (np.zeros((20, 20)), np.zeros((20, 20, 3)), np.zeros((4, 4, 3), np.uint8)):
        with pytest.raises(ValueError, match="image"):
            detection.detect_ball(bad)
    with pytest.raises(ValueError, match="colour"):
        detection.detect_posts(np.zeros((20, 20, 3), np.uint8), "red")


def _exact_circle(k, obs):
    """The pixel circle of a sphere's silhouette, from the cone geometry alone: along the line
    to the principal point the silhouette spans the normalized radii tan(psi -+ alpha)
    (psi: the centre ray's angle from the optical axis), so its centre there is their mean
    and its radius half their difference (an independent computation, not the package's)."""
    psi, phi = math.atan(math.hypot(obs.x, obs.y)), math.atan2(obs.y, obs.x)
    near, far = math.tan(psi - obs.alpha), math.tan(psi + obs.alpha)
    rc, a = (near + far) / 2, (far - near) / 2
    return (k.cx + k.fx * rc * math.cos(phi), k.cy - k.fy * rc * math.sin(phi)), k.fx * a


@pytest.mark.parametrize("ahead", [300.0, 600.0, 1500.0])
def test_tilt_from_ball_pixels_is_exact_and_the_naive_route_is_not_eq_2_18(ahead):
    """eq-2-17, eq-2-18 from pixels: a ball straight ahead (the 2D model of fig-2-4) seen as
    its exact pixel circle gives the camera's true tilt through tilt_from_ball_pixels; reading
    alpha = atan(r/f) and gamma = atan(y_c/f) off the circle instead errs (the silhouette of
    an off-axis sphere is stretched; by 0.02 to 0.4 deg in these views)."""
    k = dataclasses.replace(K_AIBO, fy=K_AIBO.fx)          # square pixels: a circle
    cam = Camera(k, CameraPose(height=150.0, tilt=0.35))
    obs = reference.ball_observation(cam, [ahead, 0.0, RHO], RHO)
    centre, radius = _exact_circle(k, obs)
    tilt = measurements.tilt_from_ball_pixels(k, centre, radius, 150.0, RHO)
    assert abs(tilt - 0.35) < 1e-9
    got = measurements.ball_from_pixels(k, centre, radius)
    assert abs(got.alpha - obs.alpha) < 1e-12 and abs(got.gamma - obs.gamma) < 1e-12
    naive = reference.tilt_from_ball(math.atan(radius / k.fx),
                                     math.atan((k.cy - centre[1]) / k.fy), 150.0, RHO)
    assert abs(naive - 0.35) > 1e-5


def test_ball_from_pixels_names_bad_arguments():
    with pytest.raises(ValueError, match="radius"):
        measurements.ball_from_pixels(K_AIBO, (100.0, 80.0), 0.0)
    with pytest.raises(ValueError, match="centre"):
        measurements.ball_from_pixels(K_AIBO, (100.0, math.nan), 5.0)
    with pytest.raises(ValueError, match="intrinsics"):
        measurements.ball_from_pixels("aibo", (100.0, 80.0), 5.0)
