r"""Logs of simulated runs and the log player (thesis §4.3.1, "Logplayer").

The thesis' log player "erlaubt das Aufnehmen und wieder Abspielen einer Bewegungstrajektorie
des Roboters. Dabei werden alle Sensordaten aufgezeichnet, sodass Reproduzierbarkeit des
Experiments gewährleistet ist". Here:

* :class:`Frame` and :class:`Log` hold one run: per frame the measured odometry increment,
  the percepts, the true pose and head pan, and whether the robot was kidnapped;
* :func:`write_log` / :func:`read_log` store a log in a documented JSON Lines file;
* the log player that replays a log into a locator and times each step -- so that locators
  are compared on identical data (the experiment of §4.3.2, figures 4.8 and 4.9) -- is
  :func:`worldmodel.experiments.replay`, with the rest of the experiments harness.

The file format (version 1)
---------------------------
UTF-8 text, one JSON object per line (JSON Lines):

line 1, the header::

    {"format": "worldmodel-log", "version": 1, "n_frames": N, "metadata": {...}}

lines 2 .. N+1, one per frame, in order::

    {"index": k, "time": t, "odometry": [dx, dy, dalpha], "truth": [x, y, alpha],
     "pan": p, "kidnapped": false, "percepts": [P, ...]}

each percept ``P`` tagged by its type::

    {"type": "line", "d": ..., "beta": ..., "t_min": ..., "t_max": ..., "false_positive": false}
    {"type": "landmark", "colour": "...", "distance": ..., "bearing": ..., "kind": "post",
     "false_positive": false}

(``"false_positive"`` may be omitted and then reads as false). Lengths in mm, angles in
rad, times in s; ``odometry`` is the increment in the robot frame
from the previous frame (:func:`worldmodel.geometry.relative_motion`, the identity at frame 0).
Floats are written with Python's ``repr`` (shortest round-tripping form), so every float reads
back bit-identical; NaN and infinities are refused. :func:`read_log` raises a ``ValueError``
naming the line for a wrong format or version, a missing or ill-typed field, a frame out of
order, or a frame count that disagrees with the header.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import _validate as v
from .geometry import Pose2D
from .percepts import LandmarkPercept, LinePercept, Percept

__all__ = [
    "LOG_FORMAT", "LOG_VERSION", "Frame", "Log", "write_log", "read_log", "log_to_lines",
    "log_from_lines",
]

Array = NDArray[np.float64]

#: The ``"format"`` value of a log file's header line.
LOG_FORMAT = "worldmodel-log"
#: The version of the file format written by :func:`write_log`.
LOG_VERSION = 1


def _pose(name: str, p: Any) -> Pose2D:
    if not isinstance(p, Pose2D):
        raise ValueError(f"{name} must be a Pose2D, got {type(p).__name__}")
    return p


@dataclass(frozen=True)
class Frame:
    """One frame of a log.

    Attributes
    ----------
    index
        Frame number, 0, 1, ...
    time
        Seconds since the start.
    odometry
        Measured increment since the previous frame, in the robot frame (identity at frame 0).
    percepts
        What the robot reported (:class:`~worldmodel.percepts.LinePercept`,
        :class:`~worldmodel.percepts.LandmarkPercept`), a tuple.
    truth
        The true pose (never shown to a locator by :func:`worldmodel.experiments.replay`).
    pan
        Head pan, rad.
    kidnapped
        True at a frame where the robot was carried away (the odometry does not show it).
    """

    index: int
    time: float
    odometry: Pose2D
    percepts: tuple[Percept, ...]
    truth: Pose2D
    pan: float = 0.0
    kidnapped: bool = False

    def __post_init__(self) -> None:
        if isinstance(self.index, bool) or not isinstance(self.index, (int, np.integer)) \
                or self.index < 0:
            raise ValueError(f"index must be an integer >= 0, got {self.index!r}")
        object.__setattr__(self, "index", int(self.index))
        object.__setattr__(self, "time", v.finite_scalar("time", self.time))
        _pose("odometry", self.odometry)
        _pose("truth", self.truth)
        ps = tuple(self.percepts)
        for i, p in enumerate(ps):
            if not isinstance(p, (LinePercept, LandmarkPercept)):
                raise ValueError(f"percepts[{i}] must be a LinePercept or LandmarkPercept, got "
                                 f"{type(p).__name__}")
        object.__setattr__(self, "percepts", ps)
        object.__setattr__(self, "pan", v.finite_scalar("pan", self.pan))
        if not isinstance(self.kidnapped, (bool, np.bool_)):
            raise ValueError(f"kidnapped must be a bool, got {self.kidnapped!r}")
        object.__setattr__(self, "kidnapped", bool(self.kidnapped))

    @property
    def lines(self) -> tuple[LinePercept, ...]:
        return tuple(p for p in self.percepts if isinstance(p, LinePercept))

    @property
    def landmarks(self) -> tuple[LandmarkPercept, ...]:
        return tuple(p for p in self.percepts if isinstance(p, LandmarkPercept))


@dataclass(frozen=True)
class Log:
    """A recorded run: ``metadata`` (JSON data: format version, field key, robot key, random
    state, description, the models used) and the ``frames``.

    ``metadata`` is stored in its JSON form (tuples become lists, keys strings), so a log
    read back from a file compares equal to the one written.
    """

    metadata: dict[str, Any]
    frames: tuple[Frame, ...]

    def __post_init__(self) -> None:
        if not isinstance(self.metadata, Mapping):
            raise ValueError(f"metadata must be a mapping, got {type(self.metadata).__name__}")
        try:
            meta = json.loads(json.dumps(dict(self.metadata), allow_nan=False))
        except (TypeError, ValueError) as exc:
            raise ValueError(f"metadata must be JSON-serialisable: {exc}") from None
        object.__setattr__(self, "metadata", meta)
        fr = tuple(self.frames)
        for i, f in enumerate(fr):
            if not isinstance(f, Frame):
                raise ValueError(f"frames[{i}] must be a Frame, got {type(f).__name__}")
            if f.index != i:
                raise ValueError(f"frames[{i}] has index {f.index}; frames must be numbered 0, 1, ...")
        object.__setattr__(self, "frames", fr)

    __hash__ = None  # type: ignore[assignment]  (metadata is a dict)

    def __len__(self) -> int:
        return len(self.frames)

    def __iter__(self) -> Iterator[Frame]:
        return iter(self.frames)

    def __getitem__(self, i: int) -> Frame:
        return self.frames[i]

    @property
    def truth(self) -> Array:
        """True poses, ``(n, 3)``."""
        return np.array([f.truth.as_tuple() for f in self.frames]).reshape(-1, 3)

    @property
    def odometry(self) -> Array:
        """Measured increments, ``(n, 3)``."""
        return np.array([f.odometry.as_tuple() for f in self.frames]).reshape(-1, 3)

    @property
    def pans(self) -> Array:
        return np.array([f.pan for f in self.frames])

    @property
    def field_key(self) -> str | None:
        return self.metadata.get("field")

    @property
    def robot_key(self) -> str | None:
        return self.metadata.get("robot")


# =========================================================================== the file format


def _percept_to_json(p: Percept) -> dict[str, Any]:
    if isinstance(p, LinePercept):
        return {"type": "line", "d": p.d, "beta": p.beta, "t_min": p.t_min, "t_max": p.t_max,
                "false_positive": p.false_positive}
    return {"type": "landmark", "colour": p.colour, "distance": p.distance,
            "bearing": p.bearing, "kind": p.kind, "false_positive": p.false_positive}


def _frame_to_json(f: Frame) -> dict[str, Any]:
    return {"index": f.index, "time": f.time, "odometry": list(f.odometry.as_tuple()),
            "truth": list(f.truth.as_tuple()), "pan": f.pan, "kidnapped": f.kidnapped,
            "percepts": [_percept_to_json(p) for p in f.percepts]}


def log_to_lines(log: Log) -> list[str]:
    """The lines (without newlines) of the file :func:`write_log` writes."""
    if not isinstance(log, Log):
        raise ValueError(f"log must be a Log, got {type(log).__name__}")
    head = {"format": LOG_FORMAT, "version": LOG_VERSION, "n_frames": len(log.frames),
            "metadata": log.metadata}
    dump = lambda obj: json.dumps(obj, allow_nan=False, ensure_ascii=False)  # noqa: E731
    return [dump(head)] + [dump(_frame_to_json(f)) for f in log.frames]


def write_log(log: Log, path: str | os.PathLike[str]) -> None:
    """Write ``log`` to ``path`` in the JSON Lines format of this module (version 1)."""
    text = "\n".join(log_to_lines(log)) + "\n"
    with open(path, "w", encoding="utf-8", newline="\n") as fh:
        fh.write(text)


class _Reader:
    def __init__(self, line_no: int) -> None:
        self.line = line_no

    def fail(self, msg: str) -> ValueError:
        return ValueError(f"line {self.line}: {msg}")

    def get(self, obj: Mapping[str, Any], key: str, what: str) -> Any:
        if key not in obj:
            raise self.fail(f"{what} is missing field {key!r}")
        return obj[key]

    def number(self, obj: Mapping[str, Any], key: str, what: str) -> float:
        val = self.get(obj, key, what)
        if isinstance(val, bool) or not isinstance(val, (int, float)) or not math.isfinite(val):
            raise self.fail(f"{what} field {key!r} must be a finite number, got {val!r}")
        return float(val)

    def boolean(self, obj: Mapping[str, Any], key: str, what: str) -> bool:
        val = self.get(obj, key, what)
        if not isinstance(val, bool):
            raise self.fail(f"{what} field {key!r} must be true or false, got {val!r}")
        return val

    def pose(self, obj: Mapping[str, Any], key: str, what: str) -> Pose2D:
        val = self.get(obj, key, what)
        if (not isinstance(val, list) or len(val) != 3
                or any(isinstance(x, bool) or not isinstance(x, (int, float)) for x in val)):
            raise self.fail(f"{what} field {key!r} must be a list of 3 numbers [x, y, alpha], "
                            f"got {val!r}")
        try:
            return Pose2D(float(val[0]), float(val[1]), float(val[2]))
        except ValueError as exc:
            raise self.fail(f"{what} field {key!r}: {exc}") from None

    def percept(self, obj: Any, i: int) -> Percept:
        what = f"percept {i}"
        if not isinstance(obj, dict):
            raise self.fail(f"{what} must be a JSON object, got {obj!r}")
        kind = self.get(obj, "type", what)
        fp = self.boolean(obj, "false_positive", what) if "false_positive" in obj else False
        try:
            if kind == "line":
                return LinePercept(self.number(obj, "d", what), self.number(obj, "beta", what),
                                   self.number(obj, "t_min", what),
                                   self.number(obj, "t_max", what), false_positive=fp)
            if kind == "landmark":
                colour = self.get(obj, "colour", what)
                lm_kind = self.get(obj, "kind", what)
                return LandmarkPercept(colour, self.number(obj, "distance", what),
                                       self.number(obj, "bearing", what), lm_kind,
                                       false_positive=fp)
        except ValueError as exc:
            if str(exc).startswith("line "):
                raise
            raise self.fail(f"{what}: {exc}") from None
        raise self.fail(f"{what} has unknown type {kind!r} (allowed: 'line', 'landmark')")


def log_from_lines(lines: Sequence[str]) -> Log:
    """Parse the lines of a log file (see the module docstring); line numbers start at 1."""
    rows = [(i + 1, s) for i, s in enumerate(lines) if s.strip()]
    if not rows:
        raise ValueError("line 1: empty file, expected a worldmodel-log header")

    def parse(no: int, text: str) -> Any:
        try:
            return json.loads(text)
        except json.JSONDecodeError as exc:
            raise ValueError(f"line {no}: not valid JSON ({exc.msg} at column {exc.colno})") from None

    no, text = rows[0]
    r = _Reader(no)
    head = parse(no, text)
    if not isinstance(head, dict) or head.get("format") != LOG_FORMAT:
        got = head.get("format") if isinstance(head, dict) else head
        raise r.fail(f"not a worldmodel log: the header must have \"format\": \"{LOG_FORMAT}\", "
                     f"got {got!r}")
    version = r.get(head, "version", "the header")
    if version != LOG_VERSION:
        raise r.fail(f"unsupported log version {version!r} (this reader knows version "
                     f"{LOG_VERSION})")
    meta = r.get(head, "metadata", "the header")
    if not isinstance(meta, dict):
        raise r.fail(f"header field 'metadata' must be a JSON object, got {meta!r}")
    n_expected = r.get(head, "n_frames", "the header")
    if isinstance(n_expected, bool) or not isinstance(n_expected, int) or n_expected < 0:
        raise r.fail(f"header field 'n_frames' must be an integer >= 0, got {n_expected!r}")
    frames: list[Frame] = []
    for no, text in rows[1:]:
        r = _Reader(no)
        obj = parse(no, text)
        what = f"frame {len(frames)}"
        if not isinstance(obj, dict):
            raise r.fail(f"{what} must be a JSON object, got {obj!r}")
        index = r.get(obj, "index", what)
        if index != len(frames) or isinstance(index, bool):
            raise r.fail(f"frame index {index!r} out of order, expected {len(frames)}")
        ps = r.get(obj, "percepts", what)
        if not isinstance(ps, list):
            raise r.fail(f"{what} field 'percepts' must be a list, got {ps!r}")
        percepts = tuple(r.percept(p, i) for i, p in enumerate(ps))
        try:
            frames.append(Frame(index, r.number(obj, "time", what),
                                r.pose(obj, "odometry", what), percepts,
                                r.pose(obj, "truth", what), r.number(obj, "pan", what),
                                r.boolean(obj, "kidnapped", what)))
        except ValueError as exc:
            if str(exc).startswith("line "):
                raise
            raise r.fail(f"{what}: {exc}") from None
    if len(frames) != n_expected:
        last = rows[-1][0]
        raise ValueError(f"line {last}: the header announces {n_expected} frames, the file "
                         f"holds {len(frames)} (truncated or appended to?)")
    return Log(meta, tuple(frames))


def read_log(path: str | os.PathLike[str]) -> Log:
    """Read a log written by :func:`write_log`.

    Raises
    ------
    ValueError
        ``"line N: ..."`` for a file that is not a version-1 worldmodel log, invalid JSON, a
        missing or ill-typed field, frames out of order, or a frame count that disagrees
        with the header.
    """
    with open(path, encoding="utf-8") as fh:
        text = fh.read()
    return log_from_lines(text.split("\n"))
