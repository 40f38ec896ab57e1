r"""Logs of simulated runs and the log player (thesis §4.3.1, "Logplayer").

The thesis' log player "erlaubt das Aufnehmen und wieder Abspielen einer Bewegungstrajektorie
des Roboters. Dabei werden alle Sensordaten aufgezeichnet, sodass Reproduzierbarkeit des
Experiments gewährleistet ist". Here:

* :class:`Frame` and :class:`Log` hold one run: per frame the measured odometry increment,
  the percepts, the true pose and head pan, and whether the robot was kidnapped;
* :func:`write_log` / :func:`read_log` store a log in a documented JSON Lines file (written
  atomically, never over an existing file unless asked; read with every rule checked);
* the log player that replays a log into a locator and times each step -- so that locators
  are compared on identical data (the experiment of §4.3.2, figures 4.8 and 4.9) -- is
  :func:`worldmodel.simulation.harness.replay`, with the rest of the experiments harness.

The file format (version 1)
---------------------------
UTF-8 text, one JSON object per line (JSON Lines), lines separated by ``"\n"`` (a ``"\r"``
before it is tolerated):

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
from the previous frame (:func:`worldmodel.core.geometry.relative_motion`, the identity at
frame 0).
Floats are written with Python's ``repr`` (shortest round-tripping form), so every float reads
back bit-identical.

What a version-1 file must satisfy (:func:`read_log` checks all of it, and :func:`write_log`
refuses to write a log that breaks it, so whatever it writes reads back equal):

* ``"format"`` is the string ``"worldmodel-log"`` and ``"version"`` the JSON integer ``1``
  (not ``true``, not ``1.0``); ``"n_frames"`` is an integer >= 0 and equals the number of
  frame lines; ``"metadata"`` is a JSON object (free-form, nested at most
  :data:`MAX_METADATA_DEPTH` levels);
* the objects have exactly the fields shown (no others; no field twice); ``"index"`` is the
  integer ``k`` of the frame's position (0, 1, ...), and the frame times strictly increase;
* every number is finite -- ``NaN``, ``Infinity`` and literals beyond the float range such as
  ``1e400`` are refused everywhere, the metadata included, as are integer literals of more than
  4300 digits (Python's limit) -- and a frame's numbers lie within sane bounds: a position,
  odometry step or percept length has magnitude at most :data:`MAX_COORDINATE` = 1e6 mm (1 km; a
  field is a few metres across), an angle (heading, pan, ``beta``, ``bearing``) at most
  :data:`MAX_ANGLE` = 1e3 rad (angles are kept in (-pi, pi]; the bound only catches garbage), a
  time at most :data:`MAX_TIME` = 1e9 s (about 32 years). The percept classes add their own
  rules (``d >= 0``, ``t_min <= t_max``, ``distance > 0``, ``kind`` ``"pylon"`` or ``"post"``, a
  non-empty ``colour``). The bounds keep a corrupted number (``1e308`` as an odometry step) from
  reaching a locator, where it would overflow to infinities and NaN;
* strings are valid Unicode (no lone surrogates such as ``"\ud800"``);
* there are no blank lines except at the end of the file.

:func:`read_log` (and :func:`log_from_lines`) raise a ``ValueError`` that starts with
``"line N: "`` -- the 1-based line of the file -- and names the field for every violation:
bytes that are not UTF-8, invalid JSON, a wrong format or version, a missing, unknown,
duplicated or ill-typed field, a number out of range, a frame out of order, or a frame count
that disagrees with the header (reported at the last line of a short file, at the first extra
line of a long one).
"""

from __future__ import annotations

import io
import itertools
import json
import math
import os
import secrets
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any, BinaryIO, TextIO

import numpy as np
from numpy.typing import NDArray

from worldmodel.core import validation as v
from worldmodel.core.geometry import Pose2D
from worldmodel.localization.percepts import (
    LandmarkPercept, LinePercept, Percept,
)

__all__ = [
    "LOG_FORMAT", "LOG_VERSION", "MAX_COORDINATE", "MAX_ANGLE", "MAX_TIME", "MAX_METADATA_DEPTH",
    "MAX_FRAME_INDEX",
    "Frame", "Log", "write_log", "read_log", "log_to_lines", "log_from_lines",
]

Array = NDArray[np.float64]

#: The ``"format"`` value of a log file's header line.
LOG_FORMAT = "worldmodel-log"
#: The version of the file format written by :func:`write_log`.
LOG_VERSION = 1
#: The largest magnitude, in mm, of a position, odometry step or percept length in a log file.
MAX_COORDINATE = 1e6
#: The largest magnitude, in rad, of an angle (heading, pan, line direction, bearing) in a log file.
MAX_ANGLE = 1e3
#: The largest magnitude, in s, of a frame time in a log file.
MAX_TIME = 1e9
#: How deeply the metadata of a log file may nest (objects and lists).
MAX_METADATA_DEPTH = 100
#: The largest frame number of a :class:`Frame`: 2**53, the integers every JSON reader keeps
#: exactly (a log at 30 fps reaches it after 9.5 million years).
MAX_FRAME_INDEX = 2 ** 53


@dataclass(frozen=True)
class Frame:
    """One frame of a log.

    Parameters
    ----------
    index : int
        Frame number, 0, 1, ... (an integer in [0, ``MAX_FRAME_INDEX``] = [0, 2**53]).
    time : float
        Seconds since the start (finite).
    odometry : Pose2D
        Measured increment since the previous frame, in the robot frame (identity at frame 0),
        mm and rad.
    percepts : sequence of Percept
        What the robot reported (:class:`~worldmodel.localization.percepts.LinePercept`,
        :class:`~worldmodel.localization.percepts.LandmarkPercept`), stored as a tuple.
    truth : Pose2D
        The true pose, mm and rad (never shown to a locator by
        :func:`worldmodel.simulation.harness.replay`).
    pan : float, optional
        Head pan, rad (finite; default 0).
    kidnapped : bool, optional
        True at a frame where the robot was carried away (the odometry does not show it);
        default False.

    Raises
    ------
    ValueError
        If ``index`` is not an integer in [0, ``MAX_FRAME_INDEX``], ``time`` or ``pan`` not
        finite, ``odometry`` or ``truth`` not a :class:`Pose2D`, ``percepts`` not a sequence
        (``None``) or holding a percept of another type, or ``kidnapped`` not a bool.
    """

    index: int
    time: float
    odometry: Pose2D
    percepts: tuple[Percept, ...]
    truth: Pose2D
    pan: float = 0.0
    kidnapped: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "index", v.integer("index", self.index, minimum=0,
                                                    maximum=MAX_FRAME_INDEX))
        object.__setattr__(self, "time", v.finite_scalar("time", self.time))
        v.instance("odometry", self.odometry, Pose2D)
        v.instance("truth", self.truth, Pose2D)
        ps = tuple(v.sequence("percepts", self.percepts,
                              "a sequence of LinePercept and LandmarkPercept"))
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
        """The line percepts of the frame, in order."""
        return tuple(p for p in self.percepts if isinstance(p, LinePercept))

    @property
    def landmarks(self) -> tuple[LandmarkPercept, ...]:
        """The landmark percepts of the frame, in order."""
        return tuple(p for p in self.percepts if isinstance(p, LandmarkPercept))


@dataclass(frozen=True)
class Log:
    """A recorded run: its ``metadata`` and its ``frames``.

    ``metadata`` is JSON data: format version, field key, robot key, random state,
    description, the models used.

    ``metadata`` is stored in its JSON form (tuples become lists, keys strings), so a log
    read back from a file compares equal to the one written.

    Parameters
    ----------
    metadata : mapping
        The run's metadata; must be JSON-serialisable (finite numbers).
    frames : sequence of Frame
        The frames, numbered 0, 1, ... in order; stored as a tuple.

    Raises
    ------
    ValueError
        If ``metadata`` is not a JSON-serialisable mapping, or a frame is not a
        :class:`Frame` or has the wrong index.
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
        """Head pans, ``(n,)``, rad."""
        return np.array([f.pan for f in self.frames])

    @property
    def field_key(self) -> str | None:
        """The metadata's ``"field"`` key, or None."""
        return self.metadata.get("field")

    @property
    def robot_key(self) -> str | None:
        """The metadata's ``"robot"`` key, or None."""
        return self.metadata.get("robot")


# =========================================================================== the file format

_HEADER_FIELDS = ("format", "version", "n_frames", "metadata")
_FRAME_FIELDS = ("index", "time", "odometry", "truth", "pan", "kidnapped", "percepts")
_LINE_FIELDS = ("type", "d", "beta", "t_min", "t_max", "false_positive")
_LANDMARK_FIELDS = ("type", "colour", "distance", "bearing", "kind", "false_positive")
#: unit -> (bound on the magnitude, the bound as printed in messages)
_BOUNDS = {"mm": (MAX_COORDINATE, "1e6 mm"), "rad": (MAX_ANGLE, "1e3 rad"),
           "s": (MAX_TIME, "1e9 s")}
_JSON_SPACE = " \t\r\n"


def _valid_text(s: str) -> bool:
    """False for a str that UTF-8 cannot hold (a lone surrogate, e.g. from ``"\\ud800"``)."""
    try:
        s.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True


class _HugeInt:
    """A JSON integer literal longer than Python converts (``sys.get_int_max_str_digits``)."""

    __slots__ = ("digits",)

    def __init__(self, digits: int) -> None:
        self.digits = digits

    def __repr__(self) -> str:
        return f"an integer literal of {self.digits} digits"


class _DuplicateField(Exception):
    """Raised from the JSON parser's object hook for a key given twice."""


def _parse_int(literal: str) -> int | _HugeInt:
    try:
        return int(literal)
    except ValueError:                      # more digits than Python converts
        return _HugeInt(len(literal.lstrip("-")))


def _json_object(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise _DuplicateField(key)
        out[key] = value
    return out


_DECODER = json.JSONDecoder(parse_int=_parse_int, object_pairs_hook=_json_object)


def _json_problem(value: Any, name: str) -> str | None:
    """What is wrong with free-form JSON data ``value`` (the metadata), or None: non-finite
    numbers, unconvertible integers, invalid Unicode, nesting beyond MAX_METADATA_DEPTH."""
    stack = [(value, name, 0)]
    while stack:                            # iterative: no RecursionError on deep data
        val, where, depth = stack.pop()
        if isinstance(val, float):
            if not math.isfinite(val):
                return f"{where} must be a finite number, got {val!r}"
        elif isinstance(val, _HugeInt):
            return f"{where} is {val!r}, more than Python converts"
        elif isinstance(val, str):
            if not _valid_text(val):
                return f"{where} is not valid Unicode text (a lone surrogate), got {v.show(val)}"
        elif isinstance(val, (dict, list)):
            if depth >= MAX_METADATA_DEPTH:
                where = where if len(where) <= 120 else where[:100] + "..."
                return f"{name} nests deeper than {MAX_METADATA_DEPTH} levels (at {where})"
            children = []
            for key, item in (val.items() if isinstance(val, dict) else enumerate(val)):
                if isinstance(key, str) and not _valid_text(key):
                    return (f"{where} has a key that is not valid Unicode text (a lone "
                            f"surrogate): {v.show(key)}")
                children.append((item, f"{where}[{v.show(key)}]", depth + 1))
            stack.extend(reversed(children))
    return None


class _Reader:
    """The checks of one line; every failure is a ``ValueError("line N: ...")``."""

    def __init__(self, line_no: int) -> None:
        self.line = line_no

    def fail(self, msg: str) -> ValueError:
        return ValueError(f"line {self.line}: {msg}")

    def parse(self, text: str) -> Any:
        if text.startswith("\ufeff"):
            raise self.fail("starts with a byte-order mark (U+FEFF); a log is UTF-8 without one")
        try:
            return _DECODER.decode(text)
        except json.JSONDecodeError as exc:
            raise self.fail(f"not valid JSON ({exc.msg} at column {exc.colno})") from None
        except _DuplicateField as exc:
            raise self.fail(f"field {exc.args[0]!r} appears twice in one JSON object") from None
        except RecursionError:
            raise self.fail("not valid JSON for a log (nested too deeply to parse)") from None

    def get(self, obj: Mapping[str, Any], key: str, what: str) -> Any:
        if key not in obj:
            raise self.fail(f"{what} is missing field {key!r}")
        return obj[key]

    def only(self, obj: Mapping[str, Any], allowed: tuple[str, ...], what: str) -> None:
        for key in obj:
            if key not in allowed:
                raise self.fail(f"{what} has unknown field {v.show(key)} (version 1 allows "
                                f"{', '.join(map(repr, allowed))})")

    def bounded(self, val: Any, name: str, unit: str) -> float:
        bound, text = _BOUNDS[unit]
        # ints are compared exactly (no OverflowError for 10**400); NaN fails the comparison
        if (isinstance(val, bool) or not isinstance(val, (int, float))
                or not -bound <= val <= bound):
            raise self.fail(f"{name} must be a finite number with |value| <= {text}, "
                            f"got {v.show(val)}")
        return float(val)

    def number(self, obj: Mapping[str, Any], key: str, what: str, unit: str) -> float:
        return self.bounded(self.get(obj, key, what), f"{what} field {key!r}", unit)

    def boolean(self, obj: Mapping[str, Any], key: str, what: str) -> bool:
        val = self.get(obj, key, what)
        if not isinstance(val, bool):
            raise self.fail(f"{what} field {key!r} must be true or false, got {v.show(val)}")
        return val

    def pose(self, obj: Mapping[str, Any], key: str, what: str) -> Pose2D:
        val = self.get(obj, key, what)
        if not isinstance(val, list) or len(val) != 3:
            raise self.fail(f"{what} field {key!r} must be a list of 3 numbers [x, y, alpha], "
                            f"got {v.show(val)}")
        x, y, a = (self.bounded(val[j], f"{what} field {key!r}[{j}] ({part})", unit)
                   for j, (part, unit) in enumerate((("x", "mm"), ("y", "mm"), ("alpha", "rad"))))
        return Pose2D(x, y, a)

    def percept(self, obj: Any, i: int) -> Percept:
        what = f"percept {i}"
        if not isinstance(obj, dict):
            raise self.fail(f"{what} must be a JSON object, got {v.show(obj)}")
        kind = self.get(obj, "type", what)
        if kind not in ("line", "landmark") or not isinstance(kind, str):
            raise self.fail(f"{what} has unknown type {v.show(kind)} (allowed: 'line', "
                            f"'landmark')")
        self.only(obj, _LINE_FIELDS if kind == "line" else _LANDMARK_FIELDS, what)
        fp = self.boolean(obj, "false_positive", what) if "false_positive" in obj else False
        try:
            if kind == "line":
                return LinePercept(self.number(obj, "d", what, "mm"),
                                   self.number(obj, "beta", what, "rad"),
                                   self.number(obj, "t_min", what, "mm"),
                                   self.number(obj, "t_max", what, "mm"), false_positive=fp)
            colour = self.get(obj, "colour", what)
            if isinstance(colour, str) and not _valid_text(colour):
                raise self.fail(f"{what} field 'colour' is not valid Unicode text (a lone "
                                f"surrogate), got {v.show(colour)}")
            lm_kind = self.get(obj, "kind", what)
            return LandmarkPercept(colour, self.number(obj, "distance", what, "mm"),
                                   self.number(obj, "bearing", what, "rad"), lm_kind,
                                   false_positive=fp)
        except ValueError as exc:
            if str(exc).startswith("line "):
                raise
            raise self.fail(f"{what}: {exc}") from None


class _LogParser:
    """Reads a log line by line: :meth:`feed` each line (1-based numbers), then :meth:`finish`.

    Used by the reader and, on its own output, by the writer."""

    def __init__(self) -> None:
        self.have_header = False
        self.n_expected = 0
        self.meta: dict[str, Any] = {}
        self.frames: list[Frame] = []
        self.prev_time = -math.inf
        self.last_no = 0                    # the last non-blank line
        self.blank: int | None = None       # a blank line not (yet) followed by content

    def feed(self, no: int, text: str | ValueError) -> None:
        """Take line ``no``: its text, or the error that decoding its bytes gave."""
        if isinstance(text, str) and not text.strip(_JSON_SPACE):
            if self.blank is None:
                self.blank = no
            return
        if self.blank is not None:
            where = "between frames" if self.have_header else "before the header"
            raise ValueError(f"line {self.blank}: blank line {where} (a log has blank lines "
                             f"only at its end)")
        if isinstance(text, ValueError):
            raise text
        self.last_no = no
        if self.have_header and len(self.frames) == self.n_expected:
            raise ValueError(f"line {no}: the header announces {self.n_expected} frames, but "
                             f"the file goes on (appended to, or a wrong 'n_frames'?)")
        r = _Reader(no)
        obj = r.parse(text)
        if self.have_header:
            self._frame(r, obj)
        else:
            self._header(r, obj)

    def _header(self, r: _Reader, head: Any) -> None:
        if not isinstance(head, dict) or head.get("format") != LOG_FORMAT:
            got = (v.show(head.get("format")) if "format" in head else "no 'format' field") \
                if isinstance(head, dict) else v.show(head)
            raise r.fail(f"not a worldmodel log: the header must have \"format\": "
                         f"\"{LOG_FORMAT}\", got {got}")
        version = r.get(head, "version", "the header")
        if type(version) is not int or version != LOG_VERSION:      # not true, not 1.0
            raise r.fail(f"unsupported log version {v.show(version)} (the header field "
                         f"'version' must be the JSON integer {LOG_VERSION}; this reader knows "
                         f"version {LOG_VERSION})")
        r.only(head, _HEADER_FIELDS, "the header")
        n_expected = r.get(head, "n_frames", "the header")
        if isinstance(n_expected, bool) or not isinstance(n_expected, int) or n_expected < 0:
            raise r.fail(f"header field 'n_frames' must be an integer >= 0, got "
                         f"{v.show(n_expected)}")
        meta = r.get(head, "metadata", "the header")
        if not isinstance(meta, dict):
            raise r.fail(f"header field 'metadata' must be a JSON object, got {v.show(meta)}")
        problem = _json_problem(meta, "header field 'metadata'")
        if problem:
            raise r.fail(problem)
        self.have_header, self.n_expected, self.meta = True, n_expected, meta

    def _frame(self, r: _Reader, obj: Any) -> None:
        k = len(self.frames)
        what = f"frame {k}"
        if not isinstance(obj, dict):
            raise r.fail(f"{what} must be a JSON object, got {v.show(obj)}")
        index = r.get(obj, "index", what)
        if isinstance(index, bool) or not isinstance(index, int):
            raise r.fail(f"{what} field 'index' must be an integer, got {v.show(index)}")
        if index != k:
            raise r.fail(f"frame index {v.show(index)} out of order, expected {k}")
        r.only(obj, _FRAME_FIELDS, what)
        time = r.number(obj, "time", what, "s")
        if not time > self.prev_time:
            raise r.fail(f"{what} field 'time' is {time!r}, not after frame {k - 1}'s time "
                         f"{self.prev_time!r} (frame times must strictly increase)")
        odometry = r.pose(obj, "odometry", what)
        truth = r.pose(obj, "truth", what)
        pan = r.number(obj, "pan", what, "rad")
        kidnapped = r.boolean(obj, "kidnapped", what)
        ps = r.get(obj, "percepts", what)
        if not isinstance(ps, list):
            raise r.fail(f"{what} field 'percepts' must be a list, got {v.show(ps)}")
        percepts = tuple(r.percept(p, i) for i, p in enumerate(ps))
        try:
            frame = Frame(index, time, odometry, percepts, truth, pan, kidnapped)
        except ValueError as exc:
            raise r.fail(f"{what}: {exc}") from None
        self.frames.append(frame)
        self.prev_time = time

    def finish(self) -> Log:
        if not self.have_header:
            raise ValueError("line 1: empty file, expected a worldmodel-log header")
        if len(self.frames) != self.n_expected:
            raise ValueError(f"line {self.last_no}: the header announces {self.n_expected} "
                             f"frames, the file holds {len(self.frames)} (truncated?)")
        try:
            return Log(self.meta, tuple(self.frames))
        except ValueError as exc:
            raise ValueError(f"line 1: {exc}") from None


# ----------------------------------------------------------------- writing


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


def _check_log(log: Any) -> Log:
    if not isinstance(log, Log):
        raise ValueError(f"log must be a Log, got {type(log).__name__}")
    return log


def _iter_lines(log: Log) -> Iterator[str]:
    """The lines of the file of ``log``, each one checked by the reader before it is yielded
    (and at the end: the log reads back equal)."""
    _check_log(log)
    check = _LogParser()
    head = {"format": LOG_FORMAT, "version": LOG_VERSION, "n_frames": len(log.frames),
            "metadata": log.metadata}
    objs = itertools.chain([head], (_frame_to_json(f) for f in log.frames))
    for no, obj in enumerate(objs, start=1):
        line = json.dumps(obj, allow_nan=False, ensure_ascii=False)
        try:
            check.feed(no, line)
        except ValueError as exc:
            raise ValueError(f"this log cannot be written in the log format (version "
                             f"{LOG_VERSION}): {exc}") from None
        yield line
    if check.finish() != log:
        raise ValueError("internal error: the log would not read back equal to itself")


def log_to_lines(log: Log) -> list[str]:
    """The lines (without newlines) of the file :func:`write_log` writes.

    Raises a ``ValueError`` for a log the file format cannot hold (a number beyond the bounds
    of the module docstring, frame times that do not strictly increase, invalid Unicode or
    too deeply nested metadata), naming the line it would have been on.

    Parameters
    ----------
    log : Log
        The log to format.

    Returns
    -------
    list of str
        The header line and one line per frame, each a JSON object.

    Raises
    ------
    ValueError
        If ``log`` is not a :class:`Log` or the file format cannot hold it (above).
    """
    return list(_iter_lines(log))


def _file_name(path: Any, allowed: str) -> str:
    """``path`` as a file name (str), or a ValueError naming ``path``."""
    name: Any = path
    if isinstance(path, os.PathLike):
        try:
            name = os.fspath(path)
        except TypeError:
            name = None
    if not isinstance(name, str):
        hint = (" (file descriptors are not accepted)"
                if isinstance(path, int) and not isinstance(path, bool) else "")
        raise ValueError(f"path must be {allowed}, got {type(path).__name__} {v.show(path)}"
                         f"{hint}")
    if not name:
        raise ValueError("path must not be an empty string")
    if "\x00" in name:
        raise ValueError(f"path must not contain a NUL character, got {name!r}")
    return name


def _is_file_object(obj: Any) -> bool:
    return (not isinstance(obj, (str, bytes, bytearray, os.PathLike))
            and callable(getattr(obj, "write", None)))


def _is_readable_file(obj: Any) -> bool:
    return (not isinstance(obj, (str, bytes, bytearray, os.PathLike))
            and callable(getattr(obj, "read", None)))


def _write_text_file(log: Log, fh: Any) -> None:
    if not isinstance(fh, io.TextIOBase) and (
            isinstance(fh, (io.RawIOBase, io.BufferedIOBase))
            or "b" in str(getattr(fh, "mode", ""))):
        raise ValueError(f"path must be a text file (opened with mode 'w' and "
                         f"encoding='utf-8'), got the binary file {v.show(fh)}")
    if getattr(fh, "closed", False) is True:
        raise ValueError(f"path must be an open file, got the closed file {v.show(fh)}")
    text = "".join(line + "\n" for line in _iter_lines(log))    # all checks before writing
    try:
        fh.write(text)
    except TypeError as exc:
        raise ValueError(f"path must be a text file whose write() takes a str, got "
                         f"{v.show(fh)} ({exc})") from None
    except UnicodeEncodeError as exc:
        raise ValueError(f"path: the text file {v.show(fh)} cannot encode the log (encoding "
                         f"{getattr(fh, 'encoding', None)!r}; open it with encoding='utf-8'): "
                         f"{exc.reason}") from None


def _exists(name: str) -> FileExistsError:
    return FileExistsError(f"path {name!r} already exists; write_log does not replace a file "
                           f"unless asked: pass overwrite=True")


def _temp_file(directory: str, base: str) -> tuple[int, str]:
    """A new file beside the target (created with O_EXCL, permissions as for open())."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
    for _ in range(100):
        tmp = os.path.join(directory, f".{base[:100]}.{secrets.token_hex(6)}.tmp")
        try:
            return os.open(tmp, flags, 0o666), tmp
        except FileExistsError:
            continue
    raise FileExistsError(f"could not create a temporary file in {directory!r}")


def _place_new(tmp: str, name: str) -> None:
    """Move the finished ``tmp`` to ``name`` unless ``name`` exists (atomically, by a hard
    link, where the file system has them)."""
    try:
        os.link(tmp, name)
    except FileExistsError:
        raise _exists(name) from None
    except OSError:                          # no hard links here: check, then rename
        if os.path.lexists(name):
            raise _exists(name) from None
        os.replace(tmp, name)
        return
    os.unlink(tmp)


def write_log(log: Log, path: str | os.PathLike[str] | TextIO, *,
              overwrite: bool = False) -> None:
    """Write ``log`` in the JSON Lines format of this module (version 1).

    A file name is written atomically: the log goes to a temporary file in the same directory,
    which then replaces ``path`` (:func:`os.replace`; without ``overwrite`` it is linked to
    ``path``, which fails if ``path`` has appeared meanwhile). If anything fails, ``path`` is
    left as it was and the temporary file is removed.

    Parameters
    ----------
    log : Log
        The :class:`Log`. Its numbers must lie within the bounds of the file format (see the
        module docstring) and its frame times strictly increase; otherwise a ``ValueError``
        names the frame and field, and nothing is written.
    path : str, os.PathLike or file object
        A file name (``str`` or ``os.PathLike``), or an open *text* file (a file object whose
        ``write`` takes a ``str``, e.g. ``open(name, "w", encoding="utf-8")`` or
        :class:`io.StringIO`), which is written with one ``write`` call and left open.
        Binary files, file descriptors and other objects are refused (``ValueError``).
    overwrite : bool, optional
        If false (the default), a ``FileExistsError`` is raised when ``path`` exists.

    Raises
    ------
    ValueError
        If ``log`` is not a :class:`Log` or the file format cannot hold it, ``overwrite`` is
        not a bool, or ``path`` is not a file name or an open text file (a binary or closed
        file, a file descriptor, an empty name or one with a NUL character), or a text file
        cannot take the log (its ``write`` does not take a ``str``, or its encoding cannot
        encode the log).
    FileExistsError
        If ``path`` exists and ``overwrite`` is false.
    IsADirectoryError
        If ``path`` is a directory.
    FileNotFoundError
        If the directory of ``path`` does not exist.
    OSError
        If writing, linking or replacing the file fails otherwise.
    """
    _check_log(log)
    if not isinstance(overwrite, (bool, np.bool_)):
        raise ValueError(f"overwrite must be True or False, got {v.show(overwrite)}")
    if _is_file_object(path):
        _write_text_file(log, path)
        return
    name = _file_name(path, "a file name (str or os.PathLike) or an open text file")
    if os.path.isdir(name):
        raise IsADirectoryError(f"path {name!r} is a directory")
    if not overwrite and os.path.lexists(name):
        raise _exists(name)
    directory, base = os.path.split(os.path.abspath(name))
    if not os.path.isdir(directory):
        raise FileNotFoundError(f"path {name!r}: the directory {directory!r} does not exist")
    fd, tmp = _temp_file(directory, base)
    try:
        with os.fdopen(fd, "wb") as fh:
            for line in _iter_lines(log):
                fh.write(line.encode("utf-8") + b"\n")
            fh.flush()
            os.fsync(fh.fileno())
        if overwrite:
            os.replace(tmp, name)
        else:
            _place_new(tmp, name)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


# ----------------------------------------------------------------- reading


def log_from_lines(lines: Iterable[str]) -> Log:
    """Parse the lines of a log file (see the module docstring); line numbers start at 1.

    ``lines`` are the file's lines as ``str`` (a trailing newline is allowed, so
    ``fh.readlines()`` works, as does ``text.split("\\n")``). Raises ``ValueError`` as
    :func:`read_log`.

    Parameters
    ----------
    lines : iterable of str
        The lines of a log file, the header first.

    Returns
    -------
    Log
        The log, validated.

    Raises
    ------
    ValueError
        ``"line N: ..."`` for a line that breaks a rule of the file format (as
        :func:`read_log`); also if ``lines`` is a single string or bytes, not iterable, or
        yields something other than a ``str``.
    """
    if isinstance(lines, (str, bytes, bytearray)) or not isinstance(lines, Iterable):
        raise ValueError(f"lines must be a sequence of str (the lines of a log file), got "
                         f"{type(lines).__name__}")
    parser = _LogParser()
    for no, text in enumerate(lines, start=1):
        if not isinstance(text, str):
            raise ValueError(f"line {no}: expected a str, got {type(text).__name__}")
        parser.feed(no, text)
    return parser.finish()


def read_log(path: str | os.PathLike[str] | TextIO | BinaryIO) -> Log:
    """Read a log written by :func:`write_log`.

    Parameters
    ----------
    path : str, os.PathLike or file object
        A file name, or an open file as :func:`write_log` takes one: a text file (opened
        with ``encoding="utf-8"``, or an :class:`io.StringIO`) or a binary one (mode ``"rb"``,
        :class:`io.BytesIO`), read from its current position to the end and left open. File
        descriptors and other objects are refused with a ``ValueError``.

    Returns
    -------
    Log
        The log, validated.

    Raises
    ------
    ValueError
        ``"line N: ..."``, naming the line and the field, for a file that is not a valid
        version-1 worldmodel log (every rule of the module docstring): bytes that are not
        UTF-8, invalid JSON, a wrong format or version, a missing, unknown, duplicated or
        ill-typed field, a number that is not finite or out of bounds, frames out of order
        or not strictly increasing in time, a blank line before the end, or a frame count
        that disagrees with the header. Also for a closed file, or a file opened for writing
        only.
    OSError
        If the file cannot be read.
    """
    if _is_readable_file(path):
        if getattr(path, "closed", False) is True:
            raise ValueError(f"path must be an open file, got the closed file {v.show(path)}")
        got = path.read()
        if isinstance(got, str):
            data = got.encode("utf-8", errors="surrogateescape")
        elif isinstance(got, (bytes, bytearray)):
            data = bytes(got)
        else:
            raise ValueError(f"path must be a file whose read() gives str or bytes, got "
                             f"{type(got).__name__} from {v.show(path)}")
    else:
        name = _file_name(path, "a file name (str or os.PathLike) or an open file")
        with open(name, "rb") as fh:
            data = fh.read()
    parser = _LogParser()
    for no, raw in enumerate(data.split(b"\n"), start=1):
        text: str | ValueError
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            text = ValueError(f"line {no}: not UTF-8 text (byte 0x{raw[exc.start]:02x} at "
                              f"byte {exc.start + 1} of the line: {exc.reason})")
        parser.feed(no, text)
    return parser.finish()
