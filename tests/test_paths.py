"""Path generators and the CSV format of poses (pkmtorque.paths)."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from pkmtorque import InputError, NameNotFound, ShapeError, paths
from pkmtorque.paths import Path

XY = ("x", "y")
XYRZ = ("x", "y", "rz")


# ------------------------------------------------------------------------------ circle
def test_circle_sample_angles_and_count():
    p = paths.circle([0.3, 0.2], 0.05, 8, XY)
    assert isinstance(p, Path) and p.kind == "circle" and p.task == XY
    assert p.poses.shape == (8, 2) and len(p) == 8 and p.times is None
    angles = np.arctan2(p.poses[:, 1] - 0.2, p.poses[:, 0] - 0.3)
    np.testing.assert_allclose(np.unwrap(angles), 2 * np.pi * np.arange(8) / 8, atol=1e-12)
    np.testing.assert_allclose(np.hypot(p.poses[:, 0] - 0.3, p.poses[:, 1] - 0.2), 0.05)


def test_circle_start_and_single_sample():
    p = paths.circle([0, 0], 1.0, 4, XY, start=math.pi / 2)
    np.testing.assert_allclose(p.poses, [[0, 1], [-1, 0], [0, -1], [1, 0]], atol=1e-15)
    one = paths.circle([0.1, 0.2], 0.5, 1, XY)
    np.testing.assert_allclose(one.poses, [[0.6, 0.2]])


def test_circle_hold():
    p = paths.circle([0.1, 0.1], 0.02, 5, XYRZ, hold={"rz": 0.3, "x": 99.0})
    np.testing.assert_allclose(p.poses[:, 2], 0.3)
    assert p.poses[:, 0].max() < 0.13  # hold of a circle coordinate is ignored
    assert "rz = 0.3 rad" in p.describe()
    # a coordinate held nowhere stays at 0; a full-pose centre holds its other values
    np.testing.assert_allclose(paths.circle([0.1, 0.1], 0.02, 3, XYRZ).poses[:, 2], 0.0)
    full = paths.circle([0.1, 0.1, -0.2], 0.02, 3, XYRZ)
    np.testing.assert_allclose(full.poses[:, 2], -0.2)
    over = paths.circle([0.1, 0.1, -0.2], 0.02, 3, XYRZ, hold={"rz": 0.4})
    np.testing.assert_allclose(over.poses[:, 2], 0.4)


def test_circle_in_other_coordinates():
    p = paths.circle([1.0, 2.0], 0.5, 4, ["y", "x", "rz"], hold={"rz": 1.0})
    assert p.task == ("y", "x", "rz")
    np.testing.assert_allclose(p.column("y"), [1.5, 1.0, 0.5, 1.0], atol=1e-15)
    np.testing.assert_allclose(p.column("rz"), 1.0)


@pytest.mark.parametrize(
    ("kwargs", "exc", "match"),
    [
        (dict(radius=0.0), InputError, "radius: expected a positive number, got 0.0"),
        (dict(radius=-1.0), InputError, "radius: expected a positive number"),
        (dict(radius=float("nan")), InputError, "radius: expected a finite number"),
        (dict(radius="big"), InputError, "radius: expected a finite number, got 'big'"),
        (dict(samples=0), InputError, r"samples: expected an integer >= 1, got 0"),
        (dict(samples=2.5), InputError, r"samples: expected an integer >= 1, got 2.5"),
        (dict(samples=True), InputError, r"samples: expected an integer"),
        (dict(center=[0.0]), InputError, r"center: expected 2 \(x, y\) or 3 values, got 1"),
        (dict(center=[0.0, math.inf]), InputError, "center: NaN or infinite"),
        (dict(center="here"), InputError, "center: expected numbers"),
        (dict(start=math.inf), InputError, "start: expected a finite number"),
        (dict(task=["x"]), InputError, r"a circle needs at least two task coordinates, got \(x\)"),
        (dict(task=["x", "theta"]), InputError, "unknown task coordinate 'theta'"),
        (
            dict(hold={"z": 1.0}),
            NameNotFound,
            r"hold: unknown task coordinate 'z' "
            r"\(valid: x, y, rz\)",
        ),
        (dict(hold={"rz": "a"}), InputError, "hold.rz: expected a finite number, got 'a'"),
    ],
)
def test_circle_errors(kwargs, exc, match):
    args = dict(center=[0.1, 0.1], radius=0.02, samples=10, task=XYRZ)
    args.update(kwargs)
    with pytest.raises(exc, match=match):
        paths.circle(**args)


# ------------------------------------------------------------------------------ hold
def test_hold_values():
    seed = [0.1, 0.2, 0.05]
    assert paths.hold_values(XYRZ, seed) == {"x": 0.1, "y": 0.2, "rz": 0.05}
    assert paths.hold_values(XYRZ, seed, ["rz=0"])["rz"] == 0.0
    assert paths.hold_values(XYRZ, seed, {"rz": 1})["rz"] == 1.0
    assert paths.hold_values(XYRZ, seed, "rz = -0.5")["rz"] == -0.5
    assert list(paths.hold_values(XYRZ, seed)) == list(XYRZ)


@pytest.mark.parametrize(
    ("overrides", "exc", "match"),
    [
        (["z=1"], NameNotFound, r"hold: unknown task coordinate 'z' \(valid: x, y, rz\)"),
        (["rz"], InputError, r"hold: expected NAME=VALUE \(e.g. rz=0\), got 'rz'"),
        (["=1"], InputError, "expected NAME=VALUE"),
        (["rz="], InputError, "expected NAME=VALUE"),
        (["rz=abc"], InputError, "hold.rz: expected a finite number, got 'abc'"),
        (["rz=nan"], InputError, "hold.rz: expected a finite number, got nan"),
    ],
)
def test_hold_errors(overrides, exc, match):
    with pytest.raises(exc, match=match):
        paths.hold_values(XYRZ, [0.1, 0.2, 0.0], overrides)


def test_hold_seed_pose_shape():
    with pytest.raises(ShapeError, match=r"seed_pose: expected 3 values \(x, y, rz\), got shape"):
        paths.hold_values(XYRZ, [0.1, 0.2])
    with pytest.raises(ShapeError, match="seed_pose: NaN"):
        paths.hold_values(XY, [0.1, math.nan])
    err = None
    try:
        paths.hold_values(XYRZ, [0, 0, 0], ["ry=1"])
    except NameNotFound as exc:
        err = exc
    assert err is not None and err.kind == "task coordinate" and err.valid == list(XYRZ)


# ------------------------------------------------------------------------------ waypoints
def test_waypoints_arc_length_spacing_and_ends():
    pts = [[0.0, 0.0], [0.3, 0.0], [0.3, 0.1]]  # length 0.4
    p = paths.waypoints(pts, 9, XY)
    assert p.kind == "waypoints" and p.poses.shape == (9, 2)
    np.testing.assert_array_equal(p.poses[0], pts[0])
    np.testing.assert_array_equal(p.poses[-1], pts[-1])
    steps = np.linalg.norm(np.diff(p.poses, axis=0), axis=1)
    # evenly spaced along the polyline: 0.05 each, except across the corner
    np.testing.assert_allclose(steps[[0, 1, 2, 3, 4, 6, 7]], 0.05, atol=1e-15)
    np.testing.assert_allclose(p.poses[6], [0.3, 0.0], atol=1e-15)
    assert "3 waypoints, length 0.4 m" in p.describe()


def test_waypoints_two_samples_are_the_ends():
    p = paths.waypoints([[0, 0, 0], [1, 1, 1]], 2, XYRZ)
    np.testing.assert_array_equal(p.poses, [[0, 0, 0], [1, 1, 1]])


def test_waypoints_duplicates_are_merged():
    p = paths.waypoints([[0, 0], [0, 0], [1, 0], [1, 0], [1, 1]], 5, XY)
    np.testing.assert_allclose(p.poses, [[0, 0], [0.5, 0], [1, 0], [1, 0.5], [1, 1]])
    assert "2 repeated waypoints merged" in p.describe()


def test_waypoints_angle_wrap():
    # 3.0 -> -3.0 goes the short way (+0.283 rad through pi), not back through 0
    p = paths.waypoints([[0.0, 0.0, 3.0], [0.1, 0.0, -3.0]], 5, XYRZ)
    d = np.diff(p.poses[:, 2])
    np.testing.assert_allclose(d, (2 * np.pi - 6.0) / 4, atol=1e-12)
    # unwrapped: the end equals the waypoint modulo 2 pi
    assert math.isclose(p.poses[-1, 2], -3.0 + 2 * np.pi, abs_tol=1e-12)
    assert math.isclose(math.remainder(p.poses[-1, 2] - -3.0, 2 * np.pi), 0.0, abs_tol=1e-12)


def test_waypoints_angle_scale():
    # a pure rotation has length angle_scale * angle
    p = paths.waypoints([[0.1, 0.1, 0.0], [0.1, 0.1, 1.0]], 3, XYRZ)
    np.testing.assert_allclose(p.poses[:, 2], [0.0, 0.5, 1.0])
    # with angle_scale 0 the rotation follows the translation alone
    pts = [[0, 0, 0], [0.1, 0, 0], [0.1, 0, 1.0], [0.2, 0, 1.0]]
    q = paths.waypoints(pts, 5, XYRZ, angle_scale=0.0)
    np.testing.assert_allclose(q.poses[:, 0], [0, 0.05, 0.1, 0.15, 0.2])
    # a weight of 0.1 m/rad: the rotation counts 0.1 m, like each translation
    r = paths.waypoints(pts, 4, XYRZ, angle_scale=0.1)
    np.testing.assert_allclose(r.poses, pts, atol=1e-15)


@pytest.mark.parametrize(
    ("points", "kwargs", "exc", "match"),
    [
        ([[0, 0]], {}, InputError, "a polyline needs at least 2 waypoints, got 1"),
        (
            [[0, 0, 0], [1, 1, 1]],
            {},
            ShapeError,
            r"expected shape \(K, 2\) for task \(x, y\), "
            r"got \(2, 3\)",
        ),
        ([[0, 0], [1, math.nan]], {}, ShapeError, "NaN or infinite values in waypoint 1"),
        ([["a", 0], [1, 1]], {}, ShapeError, "expected a"),
        ([[0, 0], [0, 0]], {}, InputError, "all 2 waypoints coincide"),
        ([[0, 0], [1, 1]], dict(samples=1), InputError, "samples: expected an integer >= 2"),
    ],
)
def test_waypoints_errors(points, kwargs, exc, match):
    args = dict(samples=10, task=XY)
    args.update(kwargs)
    with pytest.raises(exc, match=match):
        paths.waypoints(points, **args)


def test_waypoints_rotation_only_needs_a_scale():
    with pytest.raises(InputError, match="differ only in angles; give angle_scale > 0"):
        paths.waypoints([[0, 0, 0], [0, 0, 1]], 5, XYRZ, angle_scale=0.0)
    with pytest.raises(InputError, match="angle_scale: expected a number >= 0"):
        paths.waypoints([[0, 0, 0], [0, 1, 1]], 5, XYRZ, angle_scale=-1.0)


def _point_segment_distance(p, a, b):
    ab = b - a
    t = np.clip(np.dot(p - a, ab) / np.dot(ab, ab), 0.0, 1.0) if np.dot(ab, ab) else 0.0
    return float(np.linalg.norm(p - (a + t * ab)))


@settings(max_examples=60, deadline=None)
@given(
    pts=arrays(
        np.float64,
        st.tuples(st.integers(2, 6), st.just(2)),
        elements=st.floats(-1.0, 1.0, allow_nan=False, width=64),
    ),
    n=st.integers(2, 40),
)
def test_waypoints_property_on_polyline_evenly_spaced(pts, n):
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    if not np.any(np.diff(pts, axis=0) != 0):
        with pytest.raises(InputError, match="coincide"):
            paths.waypoints(pts, n, XY)
        return
    p = paths.waypoints(pts, n, XY)
    assert p.poses.shape == (n, 2)
    np.testing.assert_array_equal(p.poses[0], pts[0])
    np.testing.assert_array_equal(p.poses[-1], pts[-1])
    for pose in p.poses:
        d = min(_point_segment_distance(pose, pts[k], pts[k + 1]) for k in range(len(pts) - 1))
        assert d < 1e-9
    # arc-length stations are evenly spaced: the straight-line steps never exceed them
    steps = np.linalg.norm(np.diff(p.poses, axis=0), axis=1)
    assert np.all(steps <= seg.sum() / (n - 1) + 1e-9)


# ------------------------------------------------------------------------------ CSV
def test_csv_round_trip_full_precision(tmp_path):
    rng = np.random.default_rng(3)
    poses = rng.normal(size=(17, 3)) * np.array([1e-3, 1e5, 3.0])
    poses[0, 0] = 0.1 + 0.2  # 0.30000000000000004
    f = tmp_path / "p.csv"
    paths.write_csv(f, poses, XYRZ)
    back = paths.read_csv(f, XYRZ)
    assert back.kind == "csv" and back.times is None and back.task == XYRZ
    np.testing.assert_array_equal(back.poses, poses)
    assert f.read_text().splitlines()[0] == "x,y,rz"


def test_csv_round_trip_with_times(tmp_path):
    poses = np.array([[0.1, 0.2], [0.11, 0.21], [1 / 3, 2 / 3]])
    times = np.array([0.0, 0.01, 0.1 + 0.2])
    f = tmp_path / "t.csv"
    Path(poses, XY, times).write_csv(f)
    back = paths.read_csv(f, XY)
    np.testing.assert_array_equal(back.poses, poses)
    np.testing.assert_array_equal(back.times, times)
    assert f.read_text().splitlines()[0] == "t,x,y"
    assert "t in [0, 0.3] s" in back.describe()


def test_csv_columns_in_any_order_with_units_and_comments(tmp_path):
    f = tmp_path / "o.csv"
    f.write_text("# a hand-made path\nRZ [rad], time (s), x [m],y\n\n0.5, 0, 1, 2\n0.6,1,1.5,2.5\n")
    p = paths.read_csv(f, XYRZ)
    np.testing.assert_array_equal(p.poses, [[1, 2, 0.5], [1.5, 2.5, 0.6]])
    np.testing.assert_array_equal(p.times, [0, 1])
    # without a task, the header's order
    q = paths.read_csv(f)
    assert q.task == ("rz", "x", "y")


def test_csv_write_is_whole_or_nothing(tmp_path):
    f = tmp_path / "keep.csv"
    f.write_text("x,y\n1,2\n")
    with pytest.raises(ShapeError):
        paths.write_csv(f, [[1.0, math.nan]], XY)
    assert f.read_text() == "x,y\n1,2\n"
    with pytest.raises(InputError, match="folder .* does not exist"):
        paths.write_csv(tmp_path / "no" / "such" / "dir.csv", [[1.0, 2.0]], XY)
    assert sorted(os.listdir(tmp_path)) == ["keep.csv"]  # no temporary file left behind


@pytest.mark.parametrize(
    ("poses", "times", "match"),
    [
        ([[1.0, 2.0, 3.0]], None, r"poses: expected shape \(N, 2\) for task \(x, y\)"),
        ([[1.0, math.inf]], None, "poses: NaN or infinite"),
        ([[1.0, 2.0], [3.0, 4.0]], [0.0], r"times: expected shape \(2,\)"),
        ([[1.0, 2.0], [3.0, 4.0]], [0.0, math.nan], "times: NaN"),
    ],
)
def test_write_csv_shape_errors(tmp_path, poses, times, match):
    with pytest.raises(ShapeError, match=match):
        paths.write_csv(tmp_path / "x.csv", poses, XY, times)


def test_write_csv_time_must_increase(tmp_path):
    with pytest.raises(
        InputError,
        match=r"times: not strictly increasing at sample 1 "
        r"\(1.0 then 1.0\)",
    ):
        paths.write_csv(tmp_path / "x.csv", [[1, 2], [3, 4]], XY, [1.0, 1.0])


@pytest.mark.parametrize(
    ("text", "exc", "match"),
    [
        (
            "",
            InputError,
            r"p.csv: empty file: expected a header row naming the columns "
            r"\(t, x, y\)",
        ),
        ("# only a comment\n\n", InputError, "empty file"),
        ("x,y\n", InputError, r"p.csv: no poses after the header \(line 1\)"),
        (
            "x,y,z\n1,2,3\n",
            NameNotFound,
            r"p.csv:1: column 3: unknown column 'z' "
            r"\(valid: x, y, t, time\)",
        ),
        ("x\n1\n", InputError, r"p.csv:1: missing column y \(the task is x, y; found x\)"),
        ("t,time,x,y\n", InputError, r"p.csv:1: column 2: a second time column 'time'"),
        ("x,x,y\n", InputError, r"p.csv:1: column 2: 'x' is given twice \(also column 1\)"),
        ("x,,y\n", InputError, "p.csv:1: column 2 has no name"),
        ("x,y\n1,2\n3,abc\n", InputError, r"p.csv:3: column 2 \('y'\): not a number: 'abc'"),
        ("x,y\n1,2\n3,\n", InputError, r"p.csv:3: column 2 \('y'\): empty cell"),
        ("x,y\n1,nan\n", InputError, r"p.csv:2: column 2 \('y'\): not a finite number: 'nan'"),
        ("x,y\n1,2,3\n", InputError, r"p.csv:2: expected 2 cells \(x, y\), got 3"),
        (
            "t,x,y\n0,1,2\n0.5,1,2\n0.5,1,2\n",
            InputError,
            r"p.csv:4: column 1 \('t'\): time 0.5 s does not increase \(previous 0.5 s\)",
        ),
        ("x,y\n\n# c\n1,2\nq,2\n", InputError, r"p.csv:5: column 1 \('x'\): not a number"),
    ],
)
def test_read_csv_errors(tmp_path, text, exc, match):
    f = tmp_path / "p.csv"
    f.write_text(text)
    with pytest.raises(exc, match=match):
        paths.read_csv(f, XY)


def test_read_csv_missing_file_and_folder(tmp_path):
    with pytest.raises(InputError, match="nope.csv: no such file"):
        paths.read_csv(tmp_path / "nope.csv", XY)
    with pytest.raises(InputError, match="is a folder"):
        paths.read_csv(tmp_path, XY)


def test_read_csv_without_task_checks_names(tmp_path):
    f = tmp_path / "p.csv"
    f.write_text("x,theta\n1,2\n")
    with pytest.raises(
        NameNotFound,
        match=r"column 2: unknown column 'theta' "
        r"\(valid: x, y, z, rx, ry, rz, t, time\)",
    ):
        paths.read_csv(f)
    f.write_text("t\n1\n")
    with pytest.raises(InputError, match="no task coordinate columns"):
        paths.read_csv(f)


@settings(max_examples=50, deadline=None)
@given(
    poses=arrays(
        np.float64,
        st.tuples(st.integers(1, 8), st.just(3)),
        elements=st.floats(allow_nan=False, allow_infinity=False, width=64),
    ),
    with_times=st.booleans(),
)
def test_csv_round_trip_property(tmp_path_factory, poses, with_times):
    f = tmp_path_factory.mktemp("csv") / "r.csv"
    times = np.cumsum(np.full(len(poses), 0.1)) if with_times else None
    paths.write_csv(f, poses, XYRZ, times)
    back = paths.read_csv(f, XYRZ)
    np.testing.assert_array_equal(back.poses, poses)
    if with_times:
        np.testing.assert_array_equal(back.times, times)
    else:
        assert back.times is None


# ------------------------------------------------------------------------------ Path
def test_path_validation_and_describe():
    p = Path([[0.0, 1.0], [0.5, 1.0]], XY, kind="waypoints", description="by hand")
    assert p.describe() == (
        "waypoints path, 2 samples of (x, y); by hand; x in [0, 0.5] m, y = 1 m"
    )
    assert p.samples == 2
    with pytest.raises(NameNotFound, match="unknown task coordinate 'rz'"):
        p.column("rz")
    with pytest.raises(InputError, match="unknown path kind 'spiral'"):
        Path([[0.0, 1.0]], XY, kind="spiral")
    with pytest.raises(ShapeError, match=r"got \(0, 2\)"):
        Path(np.zeros((0, 2)), XY)
    with pytest.raises(InputError, match="task coordinate 'x' is given twice"):
        Path([[0.0, 1.0]], ["x", "x"])


def test_parse_hold_refuses_a_coordinate_given_twice():
    from pkmtorque.paths import parse_hold

    with pytest.raises(InputError, match=r"rz given twice \(rz=0.1 and rz=0.2\)"):
        parse_hold(["rz=0.1", "rz=0.2"])
    assert parse_hold({"rz": 0.1}) == {"rz": 0.1}
