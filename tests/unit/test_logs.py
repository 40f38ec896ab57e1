"""Tests of worldmodel.simulation.logs -- the log format and the log player of thesis §4.3.1.

The log player "erlaubt das Aufnehmen und wieder Abspielen einer Bewegungstrajektorie"
(§4.3.1); the comparison of §4.3.2 (fig-4-9) replays one log into several locators. The
references here are independent: floats compared bit by bit with float.hex, the file read
back with plain json, dead reckoning recomposed with 3x3 matrices of (A.3) (eq-A-4, eq-A-5),
errors with math.hypot and math.atan2.
"""

from __future__ import annotations

import dataclasses
import io
import json
import math
import os
import stat
import tempfile
import time

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from worldmodel.simulation import harness, logs
from worldmodel.simulation import simulator as sim
from worldmodel.core.geometry import Pose2D
from worldmodel.localization.percepts import LandmarkPercept, LinePercept

from ._refs import CHEAP, pose_matrix

# ----------------------------------------------------------------- helpers


def floats_of(log: logs.Log) -> list[str]:
    """Every float of every frame, as float.hex (bit-exact), in a fixed order."""
    out: list[str] = []
    for f in log.frames:
        out += [float(f.time).hex(), float(f.pan).hex()]
        out += [float(x).hex() for x in f.odometry.as_tuple() + f.truth.as_tuple()]
        for p in f.percepts:
            if isinstance(p, LinePercept):
                out += [float(x).hex() for x in (p.d, p.beta, p.t_min, p.t_max)]
            else:
                out += [float(x).hex() for x in (p.distance, p.bearing)]
    return out


@pytest.fixture(scope="module")
def scan_log() -> logs.Log:
    """fig-4-11: the Nao scan, with false lines, plus a kidnap to have both flags."""
    log = sim.nao_goal_scan_scenario(np.random.default_rng(3), n_frames=60, false_line_rate=0.5)
    assert any(p.false_positive for f in log.frames for p in f.percepts)
    return log


@pytest.fixture(scope="module")
def kidnap_log() -> logs.Log:
    return sim.kidnap_scenario(np.random.default_rng(4), n_frames=60, kidnap_frame=30)


def write_lines(tmp_path, lines, name="bad.jsonl"):
    p = tmp_path / name
    p.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return p


# =========================================================================== round trip


@pytest.mark.parametrize("which", ["scan", "kidnap"])
def test_write_read_round_trips_exactly(tmp_path, scan_log, kidnap_log, which):
    """§4.3.1 log player: a written log reads back equal, every float bit-identical, with the
    false-positive and kidnap flags."""
    log = scan_log if which == "scan" else kidnap_log
    path = tmp_path / "run.jsonl"
    logs.write_log(log, path)
    back = logs.read_log(path)
    assert back == log
    assert back.metadata == log.metadata
    assert floats_of(back) == floats_of(log)
    assert [p.false_positive for f in back for p in f.percepts] == \
        [p.false_positive for f in log for p in f.percepts]
    assert [f.kidnapped for f in back] == [f.kidnapped for f in log]
    if which == "kidnap":
        assert [f.index for f in back if f.kidnapped] == [30]


def test_file_is_the_documented_json_lines(tmp_path, kidnap_log):
    """The format: a header line, then one object per frame with tagged percepts (plain json)."""
    path = tmp_path / "run.jsonl"
    logs.write_log(kidnap_log, path)
    lines = path.read_text(encoding="utf-8").splitlines()
    assert len(lines) == 1 + len(kidnap_log)
    head = json.loads(lines[0])
    assert head["format"] == "worldmodel-log" and head["version"] == 1
    assert head["n_frames"] == len(kidnap_log)
    assert head["metadata"]["field"] == "spl" and head["metadata"]["robot"] == "nao"
    for k, text in enumerate(lines[1:]):
        obj = json.loads(text)
        assert set(obj) == {"index", "time", "odometry", "truth", "pan", "kidnapped", "percepts"}
        assert obj["index"] == k
        f = kidnap_log.frames[k]
        assert obj["truth"] == list(f.truth.as_tuple())
        for p, q in zip(obj["percepts"], f.percepts):
            assert p["type"] == ("line" if isinstance(q, LinePercept) else "landmark")


@CHEAP
@given(x=st.floats(allow_nan=False, allow_infinity=False))
def test_json_writes_floats_by_repr(x):
    """Python's json writes floats with repr, which reads back bit-identical."""
    assert json.dumps(x) == repr(x)
    assert float.hex(json.loads(json.dumps(x))) == float.hex(x)


# the file format bounds lengths by 1e6 mm, angles by 1e3 rad, times by 1e9 s
finite = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)
tiny_or_huge = st.sampled_from([5e-324, 1e-300, 1.0 + 2**-52, 1e6, 999999.9999999999, 0.1, 1 / 3])


@CHEAP
@given(d=st.one_of(st.floats(0.0, 1e6), tiny_or_huge), beta=st.floats(-math.pi, math.pi),
       t=st.tuples(finite, finite), pose=st.tuples(finite, finite, st.floats(-math.pi, math.pi)),
       dist=st.one_of(st.floats(1e-3, 1e6), tiny_or_huge), bearing=st.floats(-3.14, 3.14),
       time_=st.floats(0.0, 1e6), fp=st.booleans(), kid=st.booleans())
def test_arbitrary_floats_round_trip(d, beta, t, pose, dist, bearing, time_, fp, kid):
    """§4.3.1 (log player): any valid percept and pose numbers within the format's bounds
    survive the text format bit for bit."""
    ps = (LinePercept(d, beta, min(t), max(t), false_positive=fp),
          LandmarkPercept("blue", dist, bearing, "post", false_positive=not fp))
    p = Pose2D(*pose)
    f0 = logs.Frame(0, time_, p, ps, p, pan=beta, kidnapped=kid)
    f1 = logs.Frame(1, time_ + 1.0, Pose2D(0.0, 0.0, 0.0), (), p)
    log = logs.Log({"version": 1, "note": [d, dist]}, (f0, f1))
    back = logs.log_from_lines(logs.log_to_lines(log))
    assert back == log
    assert floats_of(back) == floats_of(log)


def test_metadata_is_stored_as_json():
    """Metadata is kept in its JSON form, so equality survives the round trip."""
    log = logs.Log({"a": (1, 2), 3: "x"}, ())
    assert log.metadata == {"a": [1, 2], "3": "x"}
    with pytest.raises(ValueError, match="metadata"):
        logs.Log({"f": float("nan")}, ())
    with pytest.raises(ValueError, match="metadata"):
        logs.Log({"f": object()}, ())


def test_frames_are_validated():
    p = Pose2D(0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="index"):
        logs.Log({}, (logs.Frame(1, 0.0, p, (), p),))
    with pytest.raises(ValueError, match="percepts"):
        logs.Frame(0, 0.0, p, ("line",), p)
    with pytest.raises(ValueError, match="odometry"):
        logs.Frame(0, 0.0, (0, 0, 0), (), p)
    with pytest.raises(ValueError, match="time"):
        logs.Frame(0, float("inf"), p, (), p)


# =========================================================================== bad files


def _good_lines(log) -> list[str]:
    return logs.log_to_lines(log)


def small_log() -> logs.Log:
    return sim.aibo_pylon_line_scenario(np.random.default_rng(0), n_frames=3)


def _mutate(lines, no, fn):
    """Apply fn to the JSON object on (1-based) line ``no``."""
    out = list(lines)
    obj = json.loads(out[no - 1])
    fn(obj)
    out[no - 1] = json.dumps(obj)
    return out


def _drop(key):
    return lambda obj: obj.pop(key)


@pytest.mark.parametrize("make, pattern", [
    (lambda ls: _mutate(ls, 1, lambda o: o.update(format="csv")), r"line 1: not a worldmodel log"),
    (lambda ls: _mutate(ls, 1, lambda o: o.update(version=2)), r"line 1: unsupported log version 2"),
    (lambda ls: _mutate(ls, 1, _drop("metadata")), r"line 1: .*missing field 'metadata'"),
    (lambda ls: _mutate(ls, 3, _drop("truth")), r"line 3: frame 1 is missing field 'truth'"),
    (lambda ls: _mutate(ls, 2, _drop("odometry")), r"line 2: frame 0 is missing field 'odometry'"),
    (lambda ls: _mutate(ls, 4, lambda o: o.update(pan="left")), r"line 4: .*'pan' must be a finite"),
    (lambda ls: _mutate(ls, 3, lambda o: o.update(truth=[1.0, 2.0])), r"line 3: .*'truth' must be a list of 3"),
    (lambda ls: _mutate(ls, 3, lambda o: o.update(kidnapped=1)), r"line 3: .*'kidnapped' must be true or false"),
    (lambda ls: _mutate(ls, 3, lambda o: o.update(index=5)), r"line 3: frame index 5 out of order"),
    (lambda ls: _mutate(ls, 2, lambda o: o["percepts"][0].update(type="ball")),
     r"line 2: percept 0 has unknown type 'ball'"),
    (lambda ls: _mutate(ls, 2, lambda o: o["percepts"][0].pop("beta")),
     r"line 2: percept 0 is missing field 'beta'"),
    (lambda ls: _mutate(ls, 2, lambda o: o["percepts"][0].update(d=-5.0)), r"line 2: percept 0: d must be >= 0"),
    (lambda ls: ls[:1] + ["{not json"] + ls[2:], r"line 2: not valid JSON"),
    (lambda ls: ls[:-1], r"line 3: the header announces 3 frames, the file holds 2"),
    (lambda ls: [], r"line 1: empty file"),
    (lambda ls: [ls[0].replace('"version": 1', '"version": NaN')], r"line 1: unsupported log version"),
])
def test_bad_files_raise_with_line_numbers(tmp_path, make, pattern):
    """read_log: wrong format/version, missing or ill-typed fields, broken JSON, truncation --
    a ValueError that names the line."""
    path = write_lines(tmp_path, make(_good_lines(small_log())))
    with pytest.raises(ValueError, match=pattern):
        logs.read_log(path)


def test_non_finite_numbers_are_refused(tmp_path):
    """NaN is accepted by Python's json parser but refused by the log reader (no silent NaN)."""
    lines = _good_lines(small_log())
    obj = json.loads(lines[2])
    obj["time"] = float("nan")
    lines[2] = json.dumps(obj)              # writes NaN
    with pytest.raises(ValueError, match=r"line 3: .*'time' must be a finite number"):
        logs.read_log(write_lines(tmp_path, lines))


# =========================================================================== writing


def _listing(directory) -> list[str]:
    return sorted(p.name for p in directory.iterdir())


@pytest.mark.parametrize("bad", [3, 0, True, False, None, 3.5, b"run.jsonl", ["run.jsonl"],
                                 object()],
                         # an object's repr holds its address: the ids must be the same in
                         # every pytest-xdist worker
                         ids=lambda v: type(v).__name__ if type(v) is object else repr(v))
def test_write_log_refuses_what_is_not_a_path_or_text_file(tmp_path, monkeypatch, bad):
    """§4.3.1 (log player): write_log takes a file name or an open text file; ints (file
    descriptors), bools, None, bytes and other objects are refused, naming ``path``."""
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ValueError, match=r"^path must be a file name \(str or os\.PathLike\) "
                                         r"or an open text file, got "):
        logs.write_log(small_log(), bad)
    with pytest.raises(ValueError, match=r"^path must be a file name"):
        logs.read_log(bad)
    assert _listing(tmp_path) == []


def test_write_log_leaves_file_descriptors_alone(tmp_path):
    """§4.3.1 (log player): an int is not written to and closed as a file descriptor (the old
    behaviour)."""
    fd = os.open(tmp_path / "fd.bin", os.O_RDWR | os.O_CREAT)
    try:
        with pytest.raises(ValueError,
                           match=r"^path must be .*\(file descriptors are not accepted\)"):
            logs.write_log(small_log(), fd)
        with pytest.raises(ValueError, match="file descriptors are not accepted"):
            logs.read_log(fd)
        assert os.fstat(fd).st_size == 0          # nothing written, and still open
        assert os.write(fd, b"still open") == 10
    finally:
        os.close(fd)


@pytest.mark.parametrize("path, pattern", [("", "path must not be an empty string"),
                                           ("a\x00b", "path must not contain a NUL")])
def test_write_log_refuses_bad_names(path, pattern):
    """§4.3.1 (log player): an empty file name or one with a NUL is refused, naming ``path``."""
    with pytest.raises(ValueError, match=pattern):
        logs.write_log(small_log(), path)


def test_write_log_refuses_binary_files(tmp_path):
    """§4.3.1 (log player): binary file objects are refused before anything is written."""
    path = tmp_path / "bin.jsonl"
    with open(path, "wb") as fh:
        with pytest.raises(ValueError, match=r"^path must be a text file .*got the binary file"):
            logs.write_log(small_log(), fh)
    assert path.read_bytes() == b""
    for fh in (io.BytesIO(), tempfile.TemporaryFile()):
        with fh:
            with pytest.raises(ValueError, match=r"^path must be a text file"):
                logs.write_log(small_log(), fh)
            assert fh.tell() == 0

    class BytesOnly:
        def __init__(self):
            self.data = b""

        def write(self, data):
            if not isinstance(data, bytes):
                raise TypeError("a bytes-like object is required, not 'str'")
            self.data += data

    sink = BytesOnly()
    with pytest.raises(ValueError, match=r"^path must be a text file whose write\(\) takes a str"):
        logs.write_log(small_log(), sink)
    assert sink.data == b""
    closed = open(tmp_path / "closed.jsonl", "w", encoding="utf-8")
    closed.close()
    with pytest.raises(ValueError, match=r"^path must be an open file"):
        logs.write_log(small_log(), closed)


def test_write_log_to_text_files(tmp_path):
    """§4.3.1 (log player): open text files work (StringIO, open(..., "w"), a temporary
    file, any object whose write takes a str); they are written once and left open."""
    log = small_log()
    want = "".join(line + "\n" for line in logs.log_to_lines(log))
    sio = io.StringIO()
    logs.write_log(log, sio)
    assert sio.getvalue() == want and not sio.closed
    assert logs.log_from_lines(sio.getvalue().split("\n")) == log
    path = tmp_path / "text.jsonl"
    with open(path, "w", encoding="utf-8") as fh:
        logs.write_log(log, fh)
        assert not fh.closed
    assert logs.read_log(path) == log
    with tempfile.NamedTemporaryFile("w+", encoding="utf-8", dir=tmp_path, delete=False) as fh:
        logs.write_log(log, fh)
        fh.seek(0)
        assert logs.log_from_lines(fh.readlines()) == log

    class Sink:
        def __init__(self):
            self.parts: list[str] = []

        def write(self, s: str) -> int:
            self.parts.append(s)
            return len(s)

    sink = Sink()
    logs.write_log(log, sink)
    assert sink.parts == [want]                 # one write: nothing partial on failure


def test_write_log_refuses_to_overwrite_unless_asked(tmp_path):
    """§4.3.1 (log player): an existing file is kept; overwrite=True replaces it."""
    log = small_log()
    path = tmp_path / "run.jsonl"
    path.write_text("precious", encoding="utf-8")
    for p in (path, str(path)):
        with pytest.raises(FileExistsError) as info:
            logs.write_log(log, p)
        assert str(path) in str(info.value) and "pass overwrite=True" in str(info.value)
    assert path.read_text(encoding="utf-8") == "precious"
    assert _listing(tmp_path) == ["run.jsonl"]
    logs.write_log(log, path, overwrite=True)
    assert logs.read_log(path) == log
    logs.write_log(log, str(path), overwrite=True)          # again, over the log
    assert logs.read_log(path) == log and _listing(tmp_path) == ["run.jsonl"]
    with pytest.raises(ValueError, match="overwrite must be True or False"):
        logs.write_log(log, tmp_path / "other.jsonl", overwrite="yes")
    (tmp_path / "dir.jsonl").mkdir()
    with pytest.raises(IsADirectoryError, match="is a directory"):
        logs.write_log(log, tmp_path / "dir.jsonl", overwrite=True)
    with pytest.raises(FileNotFoundError, match="does not exist"):
        logs.write_log(log, tmp_path / "no" / "such.jsonl")
    assert _listing(tmp_path) == ["dir.jsonl", "run.jsonl"]


def test_write_log_permissions_as_open(tmp_path):
    """§4.3.1 (log player): the temporary file does not leave the log with mkstemp's 0600: as open()
    would."""
    with open(tmp_path / "plain", "w", encoding="utf-8"):
        pass
    logs.write_log(small_log(), tmp_path / "log.jsonl")
    mode = lambda name: stat.S_IMODE(os.stat(tmp_path / name).st_mode)  # noqa: E731
    assert mode("log.jsonl") == mode("plain")


def _fail_after_first_line(monkeypatch, exc: BaseException):
    real = logs._iter_lines

    def broken(log):
        lines = real(log)
        yield next(lines)
        raise exc

    monkeypatch.setattr(logs, "_iter_lines", broken)


@pytest.mark.parametrize("exc", [RuntimeError("disk on fire"), KeyboardInterrupt()],
                         ids=["RuntimeError", "KeyboardInterrupt"])
def test_write_log_is_atomic(tmp_path, monkeypatch, exc):
    """§4.3.1 (log player): serialisation failing after the first line leaves no file (or
    the old file untouched) and no temporary file behind."""
    log = small_log()
    old = tmp_path / "old.jsonl"
    logs.write_log(circle_small := sim.circle_scenario(np.random.default_rng(1), n_frames=4),
                   old)
    before = old.read_bytes()
    _fail_after_first_line(monkeypatch, exc)
    with pytest.raises(type(exc)):
        logs.write_log(log, tmp_path / "new.jsonl")
    with pytest.raises(type(exc)):
        logs.write_log(log, old, overwrite=True)
    assert _listing(tmp_path) == ["old.jsonl"]
    assert old.read_bytes() == before
    monkeypatch.undo()
    assert logs.read_log(old) == circle_small


def test_write_log_is_atomic_when_the_log_cannot_be_written(tmp_path):
    """§4.3.1 (log player): a log whose frame 2 has an odometry of 1e308 (beyond the format's 1e6
    mm) fails at that frame, after the header and two frames went to the temporary file: no file."""
    log = small_log()
    frames = list(log.frames)
    frames[2] = dataclasses.replace(frames[2], odometry=Pose2D(1e308, 0.0, 0.0))
    bad = logs.Log(log.metadata, tuple(frames))
    with pytest.raises(ValueError, match=r"^this log cannot be written .*line 4: frame 2 field "
                                         r"'odometry'\[0\] \(x\) must be a finite number with "
                                         r"\|value\| <= 1e6 mm, got 1e\+308"):
        logs.write_log(bad, tmp_path / "bad.jsonl")
    assert _listing(tmp_path) == []
    with pytest.raises(ValueError, match="frame 2 field 'odometry'"):
        logs.log_to_lines(bad)
    with pytest.raises(ValueError, match="frame 2 field 'odometry'"):
        logs.write_log(bad, io.StringIO())


@pytest.mark.parametrize("change, pattern", [
    (lambda fs: fs.__setitem__(1, dataclasses.replace(fs[1], time=fs[0].time)),
     r"line 3: frame 1 field 'time' .*strictly increase"),
    (lambda fs: fs.__setitem__(2, dataclasses.replace(fs[2], time=1e10)),
     r"line 4: frame 2 field 'time' .*1e9 s"),
    (lambda fs: fs.__setitem__(0, dataclasses.replace(fs[0], pan=2e3)),
     r"line 2: frame 0 field 'pan' .*1e3 rad"),
    (lambda fs: fs.__setitem__(1, dataclasses.replace(
        fs[1], percepts=(LinePercept(2e6, 0.0, 0.0, 1.0),))), r"line 3: percept 0 field 'd'"),
    (lambda fs: fs.__setitem__(1, dataclasses.replace(
        # (the percept refuses such a colour since issue 25: set it behind its back)
        fs[1], percepts=((lambda p: (object.__setattr__(p, "colour", "x\ud800"), p)[1])(
            LandmarkPercept("yellow", 1.0, 0.0)),))),
     r"line 3: percept 0 field 'colour' is not valid Unicode"),
])
def test_write_log_refuses_what_read_log_would_refuse(tmp_path, change, pattern):
    """§4.3.1 (log player): the writer checks each line with the reader: what it writes reads back
    equal, and what the format cannot hold is refused with the frame and field, before any file."""
    log = small_log()
    frames = list(log.frames)
    change(frames)
    bad = logs.Log(log.metadata, tuple(frames))
    with pytest.raises(ValueError, match=pattern):
        logs.write_log(bad, tmp_path / "bad.jsonl")
    assert _listing(tmp_path) == []
    with pytest.raises(ValueError, match=r"header field 'metadata'\['a'\] is not valid Unicode"):
        logs.write_log(logs.Log({"a": "\udc80"}, ()), tmp_path / "meta.jsonl")
    assert _listing(tmp_path) == []


def test_write_log_no_clobber_race(tmp_path, monkeypatch):
    """§4.3.1 (log player): without overwrite, a file that appears while the log is being written is
    not replaced (the finished temporary file is linked, not renamed, into place)."""
    path = tmp_path / "run.jsonl"
    real = logs._iter_lines

    def racing(log):
        for i, line in enumerate(real(log)):
            if i == 1:
                path.write_text("someone else", encoding="utf-8")
            yield line

    monkeypatch.setattr(logs, "_iter_lines", racing)
    with pytest.raises(FileExistsError, match="overwrite=True"):
        logs.write_log(small_log(), path)
    assert path.read_text(encoding="utf-8") == "someone else"
    assert _listing(tmp_path) == ["run.jsonl"]


def test_write_log_without_hard_links(tmp_path, monkeypatch):
    """§4.3.1 (log player): on a file system without hard links the writer falls back to
    check-then-replace; a failing rename leaves nothing behind."""
    def no_link(src, dst, *a, **k):
        raise PermissionError("no hard links here")

    monkeypatch.setattr(os, "link", no_link)
    path = tmp_path / "run.jsonl"
    logs.write_log(small_log(), path)
    assert logs.read_log(path) == small_log() and _listing(tmp_path) == ["run.jsonl"]

    def no_rename(src, dst):
        raise OSError("rename failed")

    monkeypatch.setattr(os, "replace", no_rename)
    with pytest.raises(OSError, match="rename failed"):
        logs.write_log(small_log(), tmp_path / "second.jsonl")
    with pytest.raises(OSError, match="rename failed"):
        logs.write_log(sim.circle_scenario(np.random.default_rng(1), n_frames=2), path,
                       overwrite=True)
    assert _listing(tmp_path) == ["run.jsonl"] and logs.read_log(path) == small_log()


# =========================================================================== the log player


class Recorder:
    """A locator that records what it is given and returns a fixed pose."""

    def __init__(self) -> None:
        self.resets = 0
        self.calls: list[tuple[Pose2D, tuple]] = []

    def reset(self) -> None:
        self.resets += 1
        self.calls = []

    def step(self, odometry, percepts):
        self.calls.append((odometry, tuple(percepts)))
        return Pose2D(0.0, 0.0, 0.0)


def test_replay_dead_reckoning_errors_computed_independently(kidnap_log):
    """§4.3.2 (fig-4-9): replaying dead reckoning from the true start; estimates by 3x3 matrix
    products (eq-A-4, eq-A-5), errors by hypot and atan2 -- the kidnap shows up as a jump."""
    log = kidnap_log
    start = log.frames[0].truth
    seen = []
    res = harness.replay(log, harness.DeadReckoning(start),
                      observe=lambda f, loc, est: seen.append((f.index, est, loc.pose)))
    m = pose_matrix(*start.as_tuple())
    for k, f in enumerate(log.frames):
        if k:
            m = m @ pose_matrix(*f.odometry.as_tuple())
        x, y, a = m[0, 2], m[1, 2], math.atan2(m[1, 0], m[0, 0])
        np.testing.assert_allclose(res.estimates[k, :2], (x, y), atol=1e-6)
        assert abs(math.remainder(res.estimates[k, 2] - a, 2 * math.pi)) < 1e-9
        tx, ty, ta = f.truth.as_tuple()
        assert res.truth[k].tolist() == [tx, ty, ta]
        assert res.position_errors[k] == pytest.approx(math.hypot(x - tx, y - ty), abs=1e-6)
        want_h = math.atan2(math.sin(a - ta), math.cos(a - ta))
        assert abs(math.remainder(res.heading_errors[k] - want_h, 2 * math.pi)) < 1e-9
        assert -math.pi < res.heading_errors[k] <= math.pi
    assert res.position_errors[30] > 2000.0 > res.position_errors[29]     # the kidnap
    assert [s[0] for s in seen] == list(range(len(log)))
    assert all(s[1] == s[2] for s in seen)
    assert res.step_times.shape == (len(log),) and np.all(res.step_times >= 0)
    assert res.name == "DeadReckoning"
    summ = res.summary()
    assert summ["mean_position_error_mm"] == pytest.approx(res.position_errors.mean())
    assert summ["max_step_ms"] == pytest.approx(1e3 * res.step_times.max())
    assert summ["mean_heading_error_deg"] == pytest.approx(
        math.degrees(np.abs(res.heading_errors).mean()))


def test_exact_odometry_dead_reckoning_has_no_error():
    """eq-A-4: with exact odometry, dead reckoning from the true start follows the truth."""
    path = sim.circle_path((-1500.0, 0.0), 1000.0, 50)
    log = sim.simulate(sim.World(), path, sim.SensorModel.exact(), sim.OdometryNoise.exact(),
                       np.random.default_rng(0))
    res = harness.replay(log, harness.DeadReckoning(path[0].pose))
    assert res.position_errors.max() < 1e-8
    assert np.abs(res.heading_errors).max() < 1e-12


def test_replay_feeds_every_locator_the_same_data(scan_log):
    """§4.3.2: the same log into two locators: each gets exactly the frames' odometry and
    percepts (never the truth), after one reset; truth arrays are identical."""
    a, b = Recorder(), Recorder()
    ra, rb = harness.replay(scan_log, a), harness.replay(scan_log, b)
    assert a.resets == b.resets == 1
    want = [(f.odometry, f.percepts) for f in scan_log.frames]
    assert a.calls == want and b.calls == want
    np.testing.assert_array_equal(ra.truth, rb.truth)
    assert isinstance(a, harness.Locator) and isinstance(harness.DeadReckoning(Pose2D(0, 0, 0)),
                                                        harness.Locator)
    # replaying twice resets the locator: the second run equals the first
    dr = harness.DeadReckoning(scan_log.frames[0].truth)
    r1, r2 = harness.replay(scan_log, dr), harness.replay(scan_log, dr)
    np.testing.assert_array_equal(r1.estimates, r2.estimates)


class Sleeper(Recorder):
    def step(self, odometry, percepts):
        time.sleep(0.002)
        return super().step(odometry, percepts)


def test_replay_times_the_step_only():
    """§4.3.2 (run time, as compared in the thesis): each step is timed with perf_counter;
    the observer's time is not counted."""
    log = small_log()
    res = harness.replay(log, Sleeper(), observe=lambda *a: time.sleep(0.02))
    assert np.all(res.step_times >= 0.002)
    assert np.median(res.step_times) < 0.015


def test_replay_bad_input(scan_log):
    class Bad(Recorder):
        def step(self, odometry, percepts):
            return (0.0, 0.0, 0.0)

    with pytest.raises(ValueError, match="Pose2D"):
        harness.replay(scan_log, Bad())
    with pytest.raises(ValueError, match="locator"):
        harness.replay(scan_log, object())
    with pytest.raises(ValueError, match="log"):
        harness.replay([], Recorder())
    with pytest.raises(ValueError, match="observe"):
        harness.replay(scan_log, Recorder(), observe=3)


def test_read_log_reads_an_open_file_as_write_log_writes_one(tmp_path):
    """read_log takes what write_log takes: a text stream, and also a binary file, read from
    the current position and left open; a closed or write-only file is refused by name."""
    log = sim.circle_scenario(np.random.default_rng(5), n_frames=4)
    text = io.StringIO()
    logs.write_log(log, text)
    text.seek(0)
    back = logs.read_log(text)
    assert not text.closed and len(back.frames) == len(log.frames)
    assert [f.truth for f in back.frames] == [f.truth for f in log.frames]
    path = tmp_path / "run.jsonl"
    logs.write_log(log, path)
    with open(path, "rb") as fh:
        assert logs.read_log(fh).frames == back.frames
    with open(path, encoding="utf-8") as fh:
        assert logs.read_log(fh).frames == back.frames
    closed = io.StringIO("x")
    closed.close()
    with pytest.raises(ValueError, match="path must be an open file"):
        logs.read_log(closed)
    with pytest.raises(ValueError, match="line 1"):
        logs.read_log(io.StringIO("not json\n"))


def test_time_stats_mean_and_percentiles_fig_4_8():
    """fig-4-8: the step-time statistics the chapter and `make bench` print, worked by hand
    for steps of 1, 2, 4 and 9 ms (the mean 4 ms, what a long run costs; the median 3 ms)."""
    from worldmodel.simulation import harness

    s = harness.time_stats(np.array([0.001, 0.002, 0.004, 0.009]))
    assert s["mean_ms"] == pytest.approx(4.0)
    assert s["median_ms"] == pytest.approx(3.0)
    assert s["max_ms"] == pytest.approx(9.0)
    # linear interpolation between order statistics: p90 at rank 2.7, p99 at rank 2.97
    assert s["p90_ms"] == pytest.approx(4 + 0.7 * 5)
    assert s["p99_ms"] == pytest.approx(4 + 0.97 * 5)
    with pytest.raises(ValueError, match="step_times"):
        harness.time_stats(np.array([-0.001]))
