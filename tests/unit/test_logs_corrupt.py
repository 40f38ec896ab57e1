"""Corrupt log files -- thesis §4.3.1 (log player): the reader refuses every damaged file.

The log player must reproduce an experiment exactly (§4.3.1: "Reproduzierbarkeit des
Experiments"), so a damaged log must never be replayed as if it were whole. Every test starts
from a valid log written by the package (a small :func:`worldmodel.simulation.simulator` scenario) and
damages it -- truncation at many byte offsets, broken JSON, wrong types for every field, wrong
versions, times out of order, huge and non-finite numbers, binary garbage, a wrong frame count
-- and checks that :func:`worldmodel.simulation.logs.read_log` (and :func:`~worldmodel.simulation.logs.log_from_lines`
where the damage is expressible as text lines) raises a ``ValueError`` that starts with
``line N: `` for the right ``N`` and names the field. The expected line numbers are worked out
here from the damage done, not taken from the reader.
"""

from __future__ import annotations

import json
import uuid

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from worldmodel.simulation import logs
from worldmodel.simulation import simulator as sim
from worldmodel.localization.percepts import LandmarkPercept, LinePercept

GARBAGE = settings(max_examples=200, deadline=None, database=None)

# ----------------------------------------------------------------- the valid log and helpers

#: a note with 2-, 3- and 4-byte UTF-8 characters, so that truncation can cut a character
NOTE = "Größe des Felds — ✓ 𝔽"


@pytest.fixture(scope="module")
def good_log() -> logs.Log:
    """Five frames of the Aibo pylon-and-line scenario (fig-4-10), each seeing a line
    (percept 0) and a pylon (percept 1); a non-ASCII note in the metadata."""
    log = sim.aibo_pylon_line_scenario(np.random.default_rng(0), n_frames=5)
    log = logs.Log(dict(log.metadata, note=NOTE), log.frames)
    for f in log.frames:
        assert isinstance(f.percepts[0], LinePercept)
        assert isinstance(f.percepts[1], LandmarkPercept)
    return log


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    return tmp_path_factory.mktemp("corrupt_logs")


@pytest.fixture(scope="module")
def good_bytes(good_log, scratch) -> bytes:
    """The file as :func:`write_log` writes it."""
    path = scratch / "good.jsonl"
    logs.write_log(good_log, path)
    data = path.read_bytes()
    path.unlink()
    assert data.count(b"\n") == 1 + len(good_log) and data.endswith(b"\n")
    return data


@pytest.fixture(scope="module")
def good_lines(good_bytes) -> list[str]:
    return good_bytes.decode("utf-8").split("\n")[:-1]


def read_error(directory, data: bytes) -> str:
    """The message of the ValueError that read_log raises for a file holding ``data``."""
    path = directory / f"{uuid.uuid4().hex}.jsonl"
    path.write_bytes(data)
    try:
        with pytest.raises(ValueError) as info:
            logs.read_log(path)
    finally:
        path.unlink()
    return str(info.value)


def assert_refused(directory, damaged: bytes | list[str], line_no: int, *fragments: str) -> str:
    """read_log (and, for text lines, log_from_lines) refuse ``damaged`` with a ValueError
    that starts with ``line {line_no}: `` and contains every fragment."""
    if isinstance(damaged, bytes):
        messages = [read_error(directory, damaged)]
    else:
        messages = [read_error(directory, ("\n".join(damaged) + "\n").encode("utf-8"))]
        with pytest.raises(ValueError) as info:
            logs.log_from_lines(damaged)
        messages.append(str(info.value))
    for msg in messages:
        assert msg.startswith(f"line {line_no}: "), msg
        for fragment in fragments:
            assert fragment in msg, (fragment, msg)
    return messages[0]


def mutate(lines: list[str], no: int, fn) -> list[str]:
    """Apply ``fn`` to the JSON object on (1-based) line ``no``."""
    out = list(lines)
    obj = json.loads(out[no - 1])
    fn(obj)
    out[no - 1] = json.dumps(obj)
    return out


def substitute(lines: list[str], no: int, old: str, new: str) -> list[str]:
    """Replace the first occurrence of the text ``old`` on line ``no`` (in the header, its own
    fields come before the metadata) -- for literals plain json cannot write (10**400 digits,
    NaN in odd places)."""
    out = list(lines)
    assert old in out[no - 1], (old, out[no - 1])
    out[no - 1] = out[no - 1].replace(old, new, 1)
    return out


def setter(path: tuple, value):
    """A mutation that sets obj[path[0]][path[1]]... = value."""
    def fn(obj):
        for key in path[:-1]:
            obj = obj[key]
        obj[path[-1]] = value
    return fn


def test_the_valid_log_reads_back(good_log, good_lines, scratch):
    """§4.3.1 (log player): the undamaged starting point is accepted (and every damage below is a
    real one)."""
    assert logs.log_from_lines(good_lines) == good_log
    path = scratch / "whole.jsonl"
    logs.write_log(good_log, path)
    assert logs.read_log(path) == good_log
    path.unlink()


# =========================================================================== truncation


def truncation_line(data: bytes, cut: int) -> int:
    """The line a reader must name for ``data[:cut]``: the partial last line, or -- cut at
    a line end -- the last whole line (whose frame count falls short); 1 for nothing."""
    pieces = data[:cut].split(b"\n")
    if pieces[-1] == b"":
        return max(1, len(pieces) - 1)
    return len(pieces)


def check_truncation(directory, data: bytes, cut: int) -> None:
    n = truncation_line(data, cut)
    msg = assert_refused(directory, data[:cut], n)
    if cut == 0:
        assert "empty file" in msg
    elif data[:cut].endswith(b"\n") or data[cut:cut + 1] == b"\n":
        assert "the header announces 5 frames, the file holds" in msg
    else:
        assert "not valid JSON" in msg or "not UTF-8" in msg, msg


@pytest.mark.parametrize("k", [7])
def test_truncation_at_every_kth_byte(good_bytes, scratch, k):
    """§4.3.1 (log player): a file cut off at every k-th byte is refused, naming the line
    where it was cut (or the last whole line, when cut at a line end)."""
    cuts = list(range(0, len(good_bytes) - 1, k))
    assert len(cuts) > 100
    for cut in cuts:
        check_truncation(scratch, good_bytes, cut)


def test_truncation_around_every_line_end_and_inside_characters(good_bytes, scratch):
    """§4.3.1 (log player): cuts just before, at and after each newline, and inside each
    multi-byte UTF-8 character of the metadata note."""
    ends = [i for i, b in enumerate(good_bytes) if b == 0x0A]
    cuts = {c for e in ends[:-1] for c in (e - 1, e, e + 1)} | {ends[-1] - 1}
    start = good_bytes.index(NOTE.encode("utf-8"))
    note = NOTE.encode("utf-8")
    cuts |= {start + j for j in range(1, len(note)) if note[j] & 0xC0 == 0x80}  # mid-character
    for cut in sorted(cuts):
        check_truncation(scratch, good_bytes, cut)
    # inside the 4-byte character the message says so
    inside = start + len(note) - 2
    assert "not UTF-8 text" in assert_refused(scratch, good_bytes[:inside], 1)


def test_only_the_final_newline_may_be_cut(good_log, good_bytes, scratch):
    """§4.3.1 (log player): the one harmless truncation: the final newline (the file is still
    whole)."""
    path = scratch / "no_final_newline.jsonl"
    path.write_bytes(good_bytes[:-1])
    assert logs.read_log(path) == good_log
    path.unlink()


@GARBAGE
@given(data=st.data())
def test_random_truncations(good_bytes, scratch, data):
    """§4.3.1 (log player): a random cut anywhere before the last byte."""
    cut = data.draw(st.integers(0, len(good_bytes) - 2))
    check_truncation(scratch, good_bytes, cut)


def test_frame_line_cut_in_half(good_lines, scratch):
    """§4.3.1 (log player): a frame line cut in half -- alone, joined to the next line, or
    with the rest of the file gone."""
    half = good_lines[2][: len(good_lines[2]) // 2]
    assert_refused(scratch, good_lines[:2] + [half] + good_lines[3:], 3, "not valid JSON")
    assert_refused(scratch, good_lines[:2] + [half + good_lines[3]] + good_lines[4:], 3,
                   "not valid JSON")
    assert_refused(scratch, good_lines[:2] + [half], 3, "not valid JSON")
    # a whole frame line missing: the next frame sits on its line with the wrong index
    assert_refused(scratch, good_lines[:2] + good_lines[3:], 3,
                   "frame index 2 out of order, expected 1")


# =========================================================================== bad JSON


@pytest.mark.parametrize("no", [1, 4])
@pytest.mark.parametrize("text, fragment", [
    ("{not json", "not valid JSON"),
    ("{\"index\": 2,}", "not valid JSON"),
    ("{'index': 2}", "not valid JSON"),
    ("[1, 2", "not valid JSON"),
    ("}", "not valid JSON"),
    ("{} {}", "not valid JSON (Extra data"),
    ("undefined", "not valid JSON"),
    ("\ufeff{}", "byte-order mark"),
    ("\x0c", "not valid JSON"),                 # not JSON whitespace: not a blank line
    ("null", "got None"),
    ("42", "got 42"),
    ("\"a string\"", "got 'a string'"),
    ("[]", "got []"),
])
def test_bad_json(good_lines, scratch, no, text, fragment):
    """§4.3.1 (log player): a line that is not JSON, or not a JSON object, in the header
    (line 1) or a frame (line 4)."""
    lines = list(good_lines)
    lines[no - 1] = text
    assert_refused(scratch, lines, no, fragment)


def test_deeply_nested_json(good_lines, scratch):
    """§4.3.1 (log player): nesting too deep to parse is a ValueError with the line, not a
    RecursionError."""
    deep = "[" * 100_000 + "]" * 100_000
    assert_refused(scratch, substitute(good_lines, 3, '"pan": 0.0', f'"pan": {deep}'), 3,
                   "nested too deeply")
    assert_refused(scratch, substitute(good_lines, 1, '"metadata": {',
                                       f'"metadata": {{"deep": {deep}, '), 1,
                   "nested too deeply")
    # deep enough to parse, deeper than the metadata may nest
    nest = "[" * 150 + "]" * 150
    assert_refused(scratch, substitute(good_lines, 1, '"metadata": {',
                                       f'"metadata": {{"deep": {nest}, '), 1,
                   "header field 'metadata' nests deeper than 100 levels")


def test_duplicate_and_unknown_fields(good_lines, scratch):
    """§4.3.1 (log player): a field given twice, or a field version 1 does not have."""
    assert_refused(scratch, substitute(good_lines, 3, '"pan": 0.0', '"pan": 0.0, "pan": 1.0'),
                   3, "field 'pan' appears twice")
    assert_refused(scratch, substitute(good_lines, 1, '"version": 1', '"version": 1, "version": 1'),
                   1, "field 'version' appears twice")
    assert_refused(scratch, mutate(good_lines, 1, setter(("extra",), 1)), 1,
                   "the header has unknown field 'extra'")
    assert_refused(scratch, mutate(good_lines, 4, setter(("speed",), 1.0)), 4,
                   "frame 2 has unknown field 'speed'")
    assert_refused(scratch, mutate(good_lines, 5, setter(("percepts", 0, "colour"), "white")), 5,
                   "percept 0 has unknown field 'colour'")
    assert_refused(scratch, mutate(good_lines, 5, setter(("percepts", 1, "d"), 3.0)), 5,
                   "percept 1 has unknown field 'd'")


# =========================================================================== wrong types

NUMBER_BAD = ["1.0", "", True, False, None, [], {}, [1.0]]
BOOL_BAD = [0, 1, 0.0, "false", "true", None, [], {}]
INDEX_BAD = ["1", 1.0, True, None, [1], {}]
POSE_BAD = ["0, 0, 0", {}, None, 0.0, True, [], [0.0, 0.0], [0.0, 0.0, 0.0, 0.0],
            ["0", 0.0, 0.0], [0.0, True, 0.0], [0.0, 0.0, None], [[0.0], 0.0, 0.0],
            [0.0, {}, 0.0]]
LIST_BAD = [{}, "[]", "", None, 0, True]
PERCEPT_BAD = [None, 1, "line", [], True]

#: (path in the frame object, bad values, what the message must name)
FRAME_FIELDS = (
    [(("index",), v, "'index'") for v in INDEX_BAD]
    + [(("time",), v, "'time'") for v in NUMBER_BAD]
    + [(("odometry",), v, "'odometry'") for v in POSE_BAD]
    + [(("truth",), v, "'truth'") for v in POSE_BAD]
    + [(("pan",), v, "'pan'") for v in NUMBER_BAD]
    + [(("kidnapped",), v, "'kidnapped'") for v in BOOL_BAD]
    + [(("percepts",), v, "'percepts'") for v in LIST_BAD]
    + [(("percepts", 1), v, "percept 1 must be a JSON object") for v in PERCEPT_BAD]
    + [(("percepts", 0, "type"), v, "percept 0 has unknown type")
       for v in [None, 1, True, "LINE", "landmarks", ["line"], {}]]
    + [(("percepts", 0, f), v, f"percept 0 field '{f}'")
       for f in ("d", "beta", "t_min", "t_max") for v in NUMBER_BAD]
    + [(("percepts", 0, "false_positive"), v, "percept 0 field 'false_positive'")
       for v in BOOL_BAD]
    + [(("percepts", 1, f), v, f"percept 1 field '{f}'")
       for f in ("distance", "bearing") for v in NUMBER_BAD]
    + [(("percepts", 1, "false_positive"), v, "percept 1 field 'false_positive'")
       for v in BOOL_BAD]
    + [(("percepts", 1, "colour"), v, "percept 1: colour must be a non-empty string")
       for v in [1, None, True, "", [], {}]]
    + [(("percepts", 1, "kind"), v, "percept 1: kind must be 'pylon' or 'post'")
       for v in [1, None, "tower", "Pylon", [], {}]]
)


@pytest.mark.parametrize("path, value, names", FRAME_FIELDS,
                         ids=[f"{'.'.join(map(str, p))}={v!r}" for p, v, _ in FRAME_FIELDS])
def test_wrong_type_for_every_frame_field(good_lines, scratch, path, value, names):
    """§4.3.1 (log player): a string, bool, null, list or object where the format has
    something else, in every field of a frame (frame 1, line 3) and of both percept types."""
    assert_refused(scratch, mutate(good_lines, 3, setter(path, value)), 3, "frame 1" if
                   path[0] != "percepts" or len(path) == 1 else "percept", names)


@pytest.mark.parametrize("field, value, names", [
    ("format", v, "not a worldmodel log") for v in [None, 1, True, ["worldmodel-log"], {},
                                                     "worldmodel-log2", "WORLDMODEL-LOG", ""]
] + [
    ("n_frames", v, "header field 'n_frames' must be an integer >= 0")
    for v in ["5", 5.0, True, None, -1, [5], {}]
] + [
    ("metadata", v, "header field 'metadata' must be a JSON object")
    for v in [None, [], "x", 1, True]
], ids=lambda x: repr(x))
def test_wrong_type_for_every_header_field(good_lines, scratch, field, value, names):
    """§4.3.1 (log player): every header field with a wrong type."""
    assert_refused(scratch, mutate(good_lines, 1, setter((field,), value)), 1, names)


@pytest.mark.parametrize("no, path", [(1, ("format",)), (1, ("version",)), (1, ("n_frames",)),
                                      (1, ("metadata",))]
                         + [(3, (f,)) for f in ("index", "time", "odometry", "truth", "pan",
                                                "kidnapped", "percepts")]
                         + [(3, ("percepts", 0, f)) for f in ("type", "d", "beta", "t_min",
                                                              "t_max")]
                         + [(6, ("percepts", 1, f)) for f in ("type", "colour", "distance",
                                                              "bearing", "kind")])
def test_missing_fields(good_lines, scratch, no, path):
    """§4.3.1 (log player): every required field, left out."""
    def drop(obj):
        for key in path[:-1]:
            obj = obj[key]
        del obj[path[-1]]

    damaged = mutate(good_lines, no, drop)
    if path == ("format",):
        assert_refused(scratch, damaged, 1, "not a worldmodel log", "no 'format' field")
    elif path[-1] == "type":
        assert_refused(scratch, damaged, no, "percept", "missing field 'type'")
    else:
        assert_refused(scratch, damaged, no, f"missing field '{path[-1]}'")


def test_false_positive_may_be_omitted(good_log, good_lines):
    """§4.3.1 (log player): The documented exception: "false_positive" left out reads as false."""
    lines = mutate(good_lines, 2, lambda o: [p.pop("false_positive") for p in o["percepts"]])
    back = logs.log_from_lines(lines)
    assert back == good_log and not any(p.false_positive for p in back.frames[0].percepts)


# =========================================================================== format and version


@pytest.mark.parametrize("literal, shown", [
    ("true", "True"), ("false", "False"), ("1.0", "1.0"), ("1e0", "1.0"), ("2", "2"),
    ("0", "0"), ("-1", "-1"), ('"1"', "'1'"), ("null", "None"), ("[1]", "[1]"),
    ("NaN", "nan"), ("1" + "0" * 399, "<an integer of 400 digits>"),
    ("1" * 5000, "an integer literal of 5000 digits"),
])
def test_version_must_be_the_integer_1(good_lines, scratch, literal, shown):
    """§4.3.1 (log player): "version" must be the JSON integer 1 -- not true, not 1.0."""
    damaged = substitute(good_lines, 1, '"version": 1', f'"version": {literal}')
    assert_refused(scratch, damaged, 1, f"unsupported log version {shown} (",
                   "must be the JSON integer 1")


def test_version_missing(good_lines, scratch):
    """§4.3.1 (log player): a header without "version"."""
    assert_refused(scratch, mutate(good_lines, 1, lambda o: o.pop("version")), 1,
                   "the header is missing field 'version'")


def test_a_frame_line_first_is_not_a_log(good_lines, scratch):
    """§4.3.1 (log player): a file that starts with a frame (the header lost) is not a worldmodel
    log."""
    assert_refused(scratch, good_lines[1:], 1, "not a worldmodel log")


# =========================================================================== order and time


def test_times_must_strictly_increase(good_lines, good_log, scratch):
    """§4.3.1 (log player): a duplicate or a backward time, at the frame where it happens."""
    t1 = good_log.frames[1].time
    assert_refused(scratch, mutate(good_lines, 4, setter(("time",), t1)), 4,
                   "frame 2 field 'time'", "strictly increase")
    assert_refused(scratch, mutate(good_lines, 6, setter(("time",), 0.0)), 6,
                   "frame 4 field 'time' is 0.0", "strictly increase")
    assert_refused(scratch, mutate(good_lines, 3, setter(("time",), -0.5)), 3,
                   "frame 1 field 'time' is -0.5, not after frame 0's time 0.0")
    # just after the previous time is fine
    ok = mutate(good_lines, 3, setter(("time",), float(np.nextafter(0.0, 1.0))))
    assert logs.log_from_lines(ok).frames[1].time == 5e-324


def test_frames_in_order(good_lines, scratch):
    """§4.3.1 (log player): swapped, repeated, renumbered or skipped frames."""
    swapped = good_lines[:2] + [good_lines[3], good_lines[2]] + good_lines[4:]
    assert_refused(scratch, swapped, 3, "frame index 2 out of order, expected 1")
    repeated = good_lines[:3] + [good_lines[2]] + good_lines[3:]
    assert_refused(scratch, repeated, 4, "frame index 1 out of order, expected 2")
    assert_refused(scratch, mutate(good_lines, 2, setter(("index",), 1)), 2,
                   "frame index 1 out of order, expected 0")
    assert_refused(scratch, mutate(good_lines, 5, setter(("index",), -3)), 5,
                   "frame index -3 out of order, expected 3")
    assert_refused(scratch, substitute(good_lines, 5, '"index": 3', '"index": ' + "9" * 400), 5,
                   "frame index <an integer of 400 digits> out of order")


# =========================================================================== numbers


@pytest.mark.parametrize("path, value, bound", [
    (("odometry", 0), 1e308, "1e6 mm"), (("odometry", 1), -1e308, "1e6 mm"),
    (("odometry", 2), 1e308, "1e3 rad"), (("truth", 0), 1e7, "1e6 mm"),
    (("truth", 1), 1000000.0000000001, "1e6 mm"), (("truth", 2), 1000.0000000001, "1e3 rad"),
    (("time",), 1e308, "1e9 s"), (("time",), 1e10, "1e9 s"), (("pan",), -1e308, "1e3 rad"),
    (("percepts", 0, "d"), 1e308, "1e6 mm"), (("percepts", 0, "beta"), 1e308, "1e3 rad"),
    (("percepts", 0, "t_min"), -1e308, "1e6 mm"), (("percepts", 0, "t_max"), 1e308, "1e6 mm"),
    (("percepts", 1, "distance"), 1e308, "1e6 mm"),
    (("percepts", 1, "bearing"), -1e308, "1e3 rad"),
])
def test_absurd_magnitudes(good_lines, scratch, path, value, bound):
    """§4.3.1 (log player): a number beyond the documented bounds (1e6 mm, 1e3 rad, 1e9 s) --
    1e308 as an odometry step would overflow in the replay."""
    assert_refused(scratch, mutate(good_lines, 3, setter(path, value)), 3,
                   f"'{path[0] if len(path) < 3 else path[2]}'", f"|value| <= {bound}")


def test_the_bounds_themselves_are_accepted(good_lines):
    """§4.3.1 (log player): The bounds are inclusive: 1e6 mm and 1e3 rad read back exactly."""
    lines = mutate(good_lines, 3, setter(("truth",), [1e6, -1e6, 1e3]))
    lines = mutate(lines, 3, setter(("odometry",), [-1e6, 1e6, -1e3]))
    lines = mutate(lines, 3, setter(("percepts", 0, "t_max"), 1e6))
    back = logs.log_from_lines(lines)
    assert back.frames[1].truth.x == 1e6 and back.frames[1].odometry.y == 1e6
    assert back.frames[1].percepts[0].t_max == 1e6


@pytest.mark.parametrize("old, field", [
    ('"time": 0.03333333333333333', "'time'"), ('"pan": 0.0', "'pan'"),
    ('"kidnapped": false', "'kidnapped'"), ('"index": 1', "'index'"),
])
@pytest.mark.parametrize("literal, shown", [
    ("1" + "0" * 400, "an integer of 401 digits"),
    ("-" + "9" * 400, "an integer of 400 digits"),
    ("7" * 5000, "an integer literal of 5000 digits"),
])
def test_huge_integer_literals(good_lines, scratch, old, field, literal, shown):
    """§4.3.1 (log player): 10**400 as a JSON integer literal (float() would raise
    OverflowError) and 5000 digits (more than Python converts), in frame fields."""
    name = old.split(":")[0].strip('"')
    damaged = substitute(good_lines, 3, old, f'"{name}": {literal}')
    assert_refused(scratch, damaged, 3, field if name != "index" else "index", shown)


def test_huge_integer_in_the_odometry_and_header(good_lines, scratch):
    """§4.3.1 (log player): 10**400 in the odometry, in n_frames (a count the file cannot meet) and
    5000 digits in the header."""
    odo = json.loads(good_lines[3])["odometry"]
    damaged = substitute(good_lines, 4, json.dumps(odo),
                         json.dumps(odo).replace(repr(odo[0]), "1" + "0" * 400, 1))
    assert_refused(scratch, damaged, 4, "frame 2 field 'odometry'[0] (x)",
                   "got <an integer of 401 digits>")
    # n_frames = 10**400: the file holds 5 frames -- reported at the last line
    assert_refused(scratch, substitute(good_lines, 1, '"n_frames": 5', '"n_frames": 1' + "0" * 400),
                   6, "the header announces 1000")
    assert_refused(scratch, substitute(good_lines, 1, '"n_frames": 5', '"n_frames": ' + "1" * 5000),
                   1, "header field 'n_frames'", "an integer literal of 5000 digits")
    assert_refused(scratch, substitute(good_lines, 1, '"scenario": "aibo_pylon_line"',
                                       '"scenario": ' + "1" * 5000), 1,
                   "header field 'metadata'['scenario'] is an integer literal of 5000 digits")


def test_big_metadata_integers_are_data(good_log, good_lines):
    """§4.3.1 (log player): metadata is free-form JSON: a 400-digit integer (or 1e308) is data, kept
    exactly."""
    lines = substitute(good_lines, 1, '"scenario": "aibo_pylon_line"',
                       '"scenario": ' + "1" * 400 + ', "big": 1e308')
    back = logs.log_from_lines(lines)
    assert back.metadata["scenario"] == int("1" * 400) and back.metadata["big"] == 1e308
    assert logs.log_from_lines(logs.log_to_lines(back)) == back


@pytest.mark.parametrize("literal, shown", [("NaN", "nan"), ("Infinity", "inf"),
                                            ("-Infinity", "-inf"), ("1e400", "inf"),
                                            ("-1e400", "-inf")])
@pytest.mark.parametrize("old, field", [
    ('"time": ', "frame 3 field 'time'"), ('"pan": ', "frame 3 field 'pan'"),
    ('"odometry": [', "frame 3 field 'odometry'[0] (x)"),
    ('"truth": [', "frame 3 field 'truth'[0] (x)"),
    ('"d": ', "percept 0 field 'd'"), ('"bearing": ', "percept 1 field 'bearing'"),
])
def test_non_finite_literals_in_frames(good_lines, scratch, literal, shown, old, field):
    """§4.3.1 (log player): NaN, Infinity and 1e400 (which parses to inf) in a frame."""
    line = good_lines[4]
    start = line.index(old) + len(old)
    end = min(i for i in (line.find(",", start), line.find("]", start)) if i >= 0)
    damaged = list(good_lines)
    damaged[4] = line[:start] + literal + line[end:]
    assert_refused(scratch, damaged, 5, field, f"must be a finite number", f"got {shown}")


@pytest.mark.parametrize("literal, shown", [("NaN", "nan"), ("Infinity", "inf"),
                                            ("-Infinity", "-inf"), ("1e400", "inf")])
def test_non_finite_literals_in_metadata(good_lines, scratch, literal, shown):
    """§4.3.1 (log player): NaN in the metadata is refused with the line and the key path."""
    damaged = substitute(good_lines, 1, '"frame_time": 0.03333333333333333',
                         f'"frame_time": {literal}')
    assert_refused(scratch, damaged, 1,
                   f"header field 'metadata'['frame_time'] must be a finite number, got {shown}")
    damaged = substitute(good_lines, 1, '"camera_height": 150.0', f'"camera_height": {literal}')
    assert_refused(scratch, damaged, 1, "header field 'metadata'['world']['camera_height']")
    damaged = substitute(good_lines, 1, '"false_line_length": [300.0,',
                         f'"false_line_length": [{literal},')
    assert_refused(scratch, damaged, 1, "['perception']['false_line_length'][0] must be a finite")


def test_percept_rules_hold_in_files(good_lines, scratch):
    """§4.3.1 (log player): the percept classes' own rules, with the line: d >= 0, t_min <= t_max,
    distance > 0."""
    assert_refused(scratch, mutate(good_lines, 4, setter(("percepts", 0, "d"), -1.0)), 4,
                   "percept 0: d must be >= 0")
    assert_refused(scratch, mutate(good_lines, 4, setter(("percepts", 0, "t_min"), 5e5)), 4,
                   "percept 0: t_min must be <= t_max")
    assert_refused(scratch, mutate(good_lines, 4, setter(("percepts", 1, "distance"), 0.0)), 4,
                   "percept 1: distance")


def test_invalid_unicode_in_strings(good_lines, scratch):
    """§4.3.1 (log player): a lone surrogate ("\\ud800" in JSON) is not text: refused in a colour
    and the metadata (it could not be written back as UTF-8)."""
    assert_refused(scratch, mutate(good_lines, 3, setter(("percepts", 1, "colour"), "\ud800")), 3,
                   "percept 1 field 'colour' is not valid Unicode")
    assert_refused(scratch, mutate(good_lines, 1, setter(("metadata", "description"), "x\udfff")),
                   1, "header field 'metadata'['description'] is not valid Unicode")
    assert_refused(scratch, mutate(good_lines, 1, setter(("metadata", "\ud801"), 1)), 1,
                   "has a key that is not valid Unicode")


# =========================================================================== binary garbage


@GARBAGE
@given(garbage=st.binary(max_size=400))
def test_random_bytes_are_refused_at_line_1(scratch, garbage):
    """§4.3.1 (log player): random bytes are not a log; the first line is blamed (bytes that
    are not UTF-8, not JSON, not a header -- or an empty or blank-led file)."""
    assert_refused(scratch, garbage, 1)


@GARBAGE
@given(garbage=st.binary(min_size=1, max_size=200))
def test_random_bytes_in_place_of_a_frame(good_bytes, scratch, garbage):
    """§4.3.1 (log player): a frame line overwritten with random bytes is refused at that
    line."""
    garbage = garbage.replace(b"\n", b"")
    assume(garbage.strip(b" \t\r"))
    lines = good_bytes.split(b"\n")
    lines[3] = garbage
    assert_refused(scratch, b"\n".join(lines), 4)


@pytest.mark.parametrize("encoding", ["utf-16", "utf-16-le", "utf-16-be", "utf-32",
                                      "utf-8-sig"])
def test_other_encodings(good_bytes, scratch, encoding):
    """§4.3.1 (log player): the log re-encoded as UTF-16/32 (with or without BOM) or with a
    UTF-8 BOM is refused at line 1 -- no bare UnicodeDecodeError."""
    data = good_bytes.decode("utf-8").encode(encoding)
    msg = assert_refused(scratch, data, 1)
    assert any(s in msg for s in ("not UTF-8 text", "not valid JSON", "byte-order mark")), msg


def test_latin1_bytes_name_the_line(good_bytes, scratch):
    """§4.3.1 (log player): Invalid UTF-8 in a later line names that line and the byte."""
    lines = good_bytes.split(b"\n")
    lines[0] = lines[0].replace(b"Gr\xc3\xb6\xc3\x9fe", b"Gr\xf6\xdfe")  # Latin-1 "Größe"
    assert_refused(scratch, b"\n".join(lines), 1, "not UTF-8 text (byte 0xf6")
    lines = good_bytes.split(b"\n")
    lines[2] = lines[2].replace(b'"pan": 0.0', b'"pan": \xff0.0')
    assert_refused(scratch, b"\n".join(lines), 3, "not UTF-8 text (byte 0xff")


def test_nul_bytes(good_bytes, scratch):
    """§4.3.1 (log player): a NUL byte in a frame line, in a string, as a whole line, and a
    file of NULs."""
    lines = good_bytes.split(b"\n")
    at = lines[2].index(b'"pan"')
    assert_refused(scratch, b"\n".join(lines[:2] + [lines[2][:at] + b"\x00" + lines[2][at:]]
                                       + lines[3:]), 3, "not valid JSON")
    lines = good_bytes.split(b"\n")
    lines[4] = lines[4].replace(b'"yellow-pink"', b'"yellow\x00pink"')
    assert_refused(scratch, b"\n".join(lines), 5, "not valid JSON (Invalid control character")
    lines = good_bytes.split(b"\n")
    lines[5] = b"\x00"
    assert_refused(scratch, b"\n".join(lines), 6, "not valid JSON")
    assert_refused(scratch, b"\x00" * 64, 1, "not valid JSON")
    lines = good_bytes.split(b"\n")
    lines[3] += b"\x00"
    assert_refused(scratch, b"\n".join(lines), 4, "not valid JSON (Extra data")


# =========================================================================== empty and blank


@pytest.mark.parametrize("data", [b"", b"\n", b"\n\n\n", b"  \t\r\n", b"\r\n\r\n"])
def test_empty_file(scratch, data):
    """§4.3.1 (log player): an empty (or blank) file."""
    assert_refused(scratch, data, 1, "empty file")


def test_blank_lines_only_at_the_end(good_log, good_lines, scratch):
    """§4.3.1 (log player): a blank line inside the log is damage (a lost line?); at the end it is
    harmless, and CRLF line ends are fine."""
    assert_refused(scratch, [""] + good_lines, 1, "blank line before the header")
    assert_refused(scratch, good_lines[:3] + ["  "] + good_lines[3:], 4,
                   "blank line between frames")
    assert_refused(scratch, good_lines[:3] + ["", ""] + good_lines[3:], 4, "blank line")
    assert logs.log_from_lines(good_lines + ["", " ", "\r"]) == good_log
    assert logs.log_from_lines([s + "\r\n" for s in good_lines]) == good_log


# =========================================================================== frame count


def test_header_frame_count_disagrees(good_lines, scratch):
    """§4.3.1 (log player): n_frames larger than the frames (reported at the last line) or
    smaller (reported at the first extra frame)."""
    for n, line_no, fragment in [(6, 6, "announces 6 frames, the file holds 5"),
                                 (100, 6, "announces 100 frames, the file holds 5"),
                                 (4, 6, "announces 4 frames, but the file goes on"),
                                 (1, 3, "announces 1 frames, but the file goes on"),
                                 (0, 2, "announces 0 frames, but the file goes on")]:
        assert_refused(scratch, mutate(good_lines, 1, setter(("n_frames",), n)), line_no, fragment)
    assert_refused(scratch, good_lines[:1], 1, "announces 5 frames, the file holds 0")
    assert_refused(scratch, good_lines + good_lines[-1:], 7, "but the file goes on")
    assert_refused(scratch, good_lines + good_lines, 7, "but the file goes on")


def test_log_from_lines_argument(good_lines):
    """§4.3.1 (log player): log_from_lines wants lines: a str, bytes or a non-str line is
    refused."""
    with pytest.raises(ValueError, match="lines must be a sequence of str"):
        logs.log_from_lines("\n".join(good_lines))
    with pytest.raises(ValueError, match="lines must be a sequence of str"):
        logs.log_from_lines("\n".join(good_lines).encode())
    with pytest.raises(ValueError, match="lines must be a sequence of str"):
        logs.log_from_lines(5)
    with pytest.raises(ValueError, match=r"^line 3: expected a str, got bytes"):
        logs.log_from_lines(good_lines[:2] + [good_lines[2].encode()] + good_lines[3:])
