"""Tests of worldmodel.vision.walk: the walking robot whose joints lie (thesis §2.4, §2.2.5).

The sway is recovered from the output by a least-squares sinusoid fit and a periodogram
written here (not the model's formulas); the neck chain against (2.38)/(2.39) typed in from
the thesis; the lifted body against the rotation of a point about the pivot, done by hand.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from worldmodel.vision import walk
from worldmodel.vision.camera import CameraPose

DEG = math.pi / 180
QUIET = walk.Gait(neck_noise=0.0, seen_fraction=0.0)


def fit_sinusoid(t: np.ndarray, y: np.ndarray, f: float) -> tuple[float, float]:
    """Amplitude and offset of the best sinusoid of frequency f (least squares)."""
    a = np.column_stack([np.sin(2 * math.pi * f * t), np.cos(2 * math.pi * f * t),
                         np.ones_like(t)])
    c, *_ = np.linalg.lstsq(a, y, rcond=None)
    return math.hypot(c[0], c[1]), c[2]


def peak_frequency(t: np.ndarray, y: np.ndarray) -> float:
    spec = np.abs(np.fft.rfft(y - y.mean()))
    freqs = np.fft.rfftfreq(len(y), t[1] - t[0])
    return float(freqs[np.argmax(spec)])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_sway_amplitude_and_frequency_are_recovered_fig_2_17(seed):
    """fig-2-17: a body pitching by 2 deg at 3 Hz and rolling by 3 deg at 1.5 Hz (nothing
    else): the true camera's tilt and roll oscillate at those frequencies (periodogram peak
    within 0.05 Hz) and amplitudes (within 2 %; a roll r of the body about the robot's x axis
    is, for a camera tilted by beta, a roll atan(tan(r)/cos(beta)) about the optical axis);
    the joints, seeing none of it, stay constant."""
    g = walk.Gait(tilt_amplitude=2 * DEG, tilt_frequency=3.0, roll_amplitude=3 * DEG,
                  roll_frequency=1.5, neck_noise=0.0, seen_fraction=0.0)
    body = walk.Body(head_tilt=10 * DEG, height=300.0)
    tr = walk.walk(body, g, duration=8.0, fps=30.0, rng=np.random.default_rng(seed))
    tilt = np.array([p.tilt for p in tr.true])
    roll = np.array([p.roll for p in tr.true])
    assert peak_frequency(tr.t, tilt) == pytest.approx(3.0, abs=0.05)
    assert peak_frequency(tr.t, roll) == pytest.approx(1.5, abs=0.05)
    amp, mean = fit_sinusoid(tr.t, tilt, 3.0)
    assert amp == pytest.approx(2 * DEG, rel=0.02) and mean == pytest.approx(10 * DEG, abs=1e-3)
    amp_r, _ = fit_sinusoid(tr.t, roll, 1.5)
    assert amp_r == pytest.approx(math.atan(math.tan(3 * DEG) / math.cos(10 * DEG)), rel=0.02)
    joint = np.array([(p.tilt, p.roll, p.height) for p in tr.joint])
    np.testing.assert_allclose(joint, joint[:1].repeat(len(joint), 0), atol=1e-12)


def test_joints_see_their_fraction_of_the_sway():
    """The kinematic chain registers ``seen_fraction`` of the sway: the joint tilt's
    sinusoid has that fraction of the true one's amplitude, and the error the rest."""
    g = walk.Gait(tilt_amplitude=3 * DEG, tilt_frequency=2.0, neck_noise=0.0,
                  seen_fraction=0.3)
    tr = walk.walk(walk.Body(head_tilt=0.2), g, duration=6.0, fps=30.0,
                   rng=np.random.default_rng(3))
    jt = np.array([p.tilt for p in tr.joint])
    assert fit_sinusoid(tr.t, jt, 2.0)[0] == pytest.approx(0.9 * DEG, rel=0.02)
    assert fit_sinusoid(tr.t, tr.tilt_error, 2.0)[0] == pytest.approx(2.1 * DEG, rel=0.02)


def test_walk_is_seeded():
    """The same seed gives the same trace, another seed another one; an int seed is refused."""
    a, b, c = (walk.walk(walk.AIBO, walk.AIBO_WALKING, duration=2.0, fps=30.0,
                         rng=np.random.default_rng(s)) for s in (7, 7, 8))
    assert a.true == b.true and a.joint == b.joint
    assert a.true != c.true
    with pytest.raises(ValueError, match="rng"):
        walk.walk(walk.AIBO, walk.AIBO_WALKING, duration=2.0, fps=30.0, rng=7)


def test_neck_noise_and_play():
    """Neck play is a constant offset between the true and the read head tilt, the sensor's
    noise white with the stated standard deviation (within 10 % over 3000 frames)."""
    g = walk.Gait(neck_noise=0.5 * DEG, neck_offset=1.5 * DEG, seen_fraction=0.0)
    tr = walk.walk(walk.Body(head_tilt=0.1, height=200.0), g, duration=100.0, fps=30.0,
                   rng=np.random.default_rng(4))
    err = tr.tilt_error
    assert np.mean(err) == pytest.approx(-1.5 * DEG, abs=0.03 * DEG)
    assert np.std(err) == pytest.approx(0.5 * DEG, rel=0.1)
    lag1 = np.corrcoef(err[:-1], err[1:])[0, 1]
    assert abs(lag1) < 0.1                                     # white


def test_unknown_contact_is_held_per_step():
    """Each step lands on an unknown contact: an unseen pitch constant within a step,
    new at every step -- about duration * step_frequency distinct values, spread with the
    stated standard deviation (within 25 % over 120 steps)."""
    g = walk.Gait(contact_noise=1.0 * DEG, step_frequency=2.0, neck_noise=0.0,
                  seen_fraction=0.0)
    tr = walk.walk(walk.Body(head_tilt=0.1, height=200.0), g, duration=60.0, fps=30.0,
                   rng=np.random.default_rng(5))
    jumps = np.flatnonzero(np.abs(np.diff(tr.body_pitch)) > 1e-12)
    assert 119 <= len(jumps) <= 121
    assert np.all(np.diff(jumps) >= 14)                        # held for 1/2 s = 15 frames
    levels = tr.body_pitch[np.concatenate([[0], jumps + 1])]
    assert np.std(levels) == pytest.approx(1.0 * DEG, rel=0.25)
    np.testing.assert_allclose(tr.tilt_error, -tr.body_pitch, atol=1e-12)


def test_aibo_camera_follows_the_neck_chain_eq_2_38_eq_2_39():
    """eq-2-38, eq-2-39: the Aibo's level camera is at h = H + l1 cos(phi) - l2 sin(pi/2 -
    theta - phi) with tilt beta = pi - theta + phi, phi the neck angle for the head tilt."""
    neck = walk.NeckChain(H=180.0, l1=50.0, l2=40.0, theta=math.pi / 2)
    for beta in (0.0, 8 * DEG, 25 * DEG):
        phi = neck.theta + beta - math.pi                     # (2.39) solved
        h = 180.0 + 50.0 * math.cos(phi) - 40.0 * math.sin(math.pi / 2 - neck.theta - phi)
        body = walk.Body(head_tilt=beta, neck=neck)
        assert body.level_camera() == pytest.approx((h, beta), abs=1e-12)
        tr = walk.walk(body, QUIET, duration=0.5, fps=10.0, rng=np.random.default_rng(0))
        assert tr.joint[0].height == pytest.approx(h, abs=1e-9)
        assert tr.joint[0].tilt == pytest.approx(beta, abs=1e-12)


def test_lifted_rear_legs_tilt_the_camera_unseen_fig_2_15():
    """fig-2-15: lifting the Aibo's rear legs pitches the body by about 30 deg about its
    front paws: afterwards the true camera looks 30 deg further down, lower and further
    forward -- the camera point (a, h) ahead of and above the pivot turned by 30 deg -- and the
    joints report nothing of it."""
    body = dataclasses.replace(walk.AIBO, head_tilt=0.0)
    tr = walk.walk(body, QUIET, duration=3.0, fps=30.0, rng=np.random.default_rng(0),
                   lift=30 * DEG, lift_start=1.0, lift_ramp=1.0)
    h, beta = body.level_camera()
    a = body.pivot
    p = 30 * DEG
    before, after = tr.true[0], tr.true[-1]
    assert before.tilt == pytest.approx(beta) and before.height == pytest.approx(h)
    assert after.tilt == pytest.approx(beta + p, abs=1e-12)
    assert after.height == pytest.approx(h * math.cos(p) - a * math.sin(p), abs=1e-9)
    assert after.x == pytest.approx(a * math.cos(p) + h * math.sin(p) - a, abs=1e-9)
    assert tr.joint[-1] == tr.joint[0]
    mid = np.array([q.tilt for q in tr.true])[(tr.t > 1.0) & (tr.t < 2.0)]
    assert np.all(np.diff(mid) > 0)                            # ramped in smoothly


def test_pose_from_rotation_round_trip():
    """pose_from_rotation inverts CameraPose.rotation_camera_to_robot (Z-Y-X angles)."""
    for tilt, roll, pan in ((0.3, 0.1, -0.2), (-0.4, -0.5, 2.0), (1.2, 0.0, 0.0)):
        pose = CameraPose(150.0, tilt=tilt, roll=roll, pan=pan)
        back = walk.pose_from_rotation(pose.rotation_camera_to_robot(), height=150.0)
        assert (back.tilt, back.roll, back.pan) == pytest.approx((tilt, roll, pan), abs=1e-12)


def test_presets_are_the_documented_values():
    """The presets hold the values their documentation states (in degrees and Hz)."""
    g = walk.AIBO_WALKING
    assert (g.tilt_amplitude / DEG, g.tilt_frequency, g.roll_amplitude / DEG,
            g.roll_frequency, g.seen_fraction) == pytest.approx((1.5, 3.6, 2.0, 1.8, 0.3))
    h = walk.HUMANOID_WALKING
    assert (h.tilt_amplitude / DEG, h.roll_amplitude / DEG, h.contact_noise / DEG) == \
        pytest.approx((3.0, 4.0, 1.0))
    assert walk.AIBO_STANDING.tilt_amplitude == 0 and walk.AIBO_STANDING.neck_offset > 0
    assert walk.AIBO.level_camera()[0] == pytest.approx(150.0, abs=5.0)   # appendix B.1


def test_walk_refuses_bad_input():
    """Bad input is a ValueError naming the argument."""
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="duration"):
        walk.walk(walk.AIBO, walk.AIBO_WALKING, duration=-1.0, fps=30.0, rng=rng)
    with pytest.raises(ValueError, match="head_tilt"):
        walk.walk(walk.AIBO, walk.AIBO_WALKING, duration=1.0, fps=10.0, rng=rng,
                  head_tilt=np.zeros(3))
    with pytest.raises(ValueError, match="seen_fraction"):
        walk.Gait(seen_fraction=1.5)
    with pytest.raises(ValueError, match="lift"):
        walk.walk(walk.AIBO, walk.AIBO_WALKING, duration=1.0, fps=10.0, rng=rng, lift=2.0)
