"""Grids of task poses (pkmtorque.design.grid): parsing, order, neighbours, held values."""

from __future__ import annotations

import numpy as np
import pytest

from pkmtorque.design.grid import make_grid, parse_grid, parse_hold
from pkmtorque.errors import InputError, NameNotFound

TASK = ("x", "y", "rz")
SEED = np.array([0.1, 0.2, 0.3])


def test_parse_grid_text():
    assert parse_grid("x=0:0.2:3, y=-1:1:5") == {"x": (0.0, 0.2, 3), "y": (-1.0, 1.0, 5)}


@pytest.mark.parametrize(
    "text, key",
    [
        ("", "grid"),
        ("x=0:1", "grid"),
        ("x=0:1:2,", "grid"),
        ("x0:1:2", "grid"),
        ("x=0:1:2,x=0:1:3", "grid"),
        ("x=a:1:2", "grid.x"),
        ("x=0:inf:2", "grid.x"),
        ("x=0:1:2.5", "grid.x"),
    ],
)
def test_parse_grid_errors(text, key):
    with pytest.raises(InputError) as info:
        parse_grid(text)
    assert info.value.key == key


def test_order_held_values_and_shape():
    g = make_grid(TASK, SEED, {"x": (0.0, 1.0, 3), "y": (5.0, 6.0, 2)})
    assert g.shape == (3, 2)
    assert g.held == {"rz": 0.3}
    # the first swept coordinate varies slowest
    assert g.poses.tolist() == [
        [0.0, 5.0, 0.3],
        [0.0, 6.0, 0.3],
        [0.5, 5.0, 0.3],
        [0.5, 6.0, 0.3],
        [1.0, 5.0, 0.3],
        [1.0, 6.0, 0.3],
    ]
    assert g.reshape(np.arange(6))[2, 1] == 5
    # swept in another order than the task's
    h = make_grid(TASK, SEED, "rz=0:1:2,x=1:1:1", hold="y=7")
    assert h.names == ("rz", "x") and h.held == {"y": 7.0}
    assert h.poses.tolist() == [[1.0, 7.0, 0.0], [1.0, 7.0, 1.0]]
    assert "rz 0..1 (2)" in h.describe() and "y = 7" in h.describe()
    assert h.to_dict() == {"axes": {"rz": [0.0, 1.0, 2], "x": [1.0, 1.0, 1]}, "hold": {"y": 7.0}}


def test_neighbours_are_the_grid_steps():
    g = make_grid(TASK, SEED, {"x": (0.0, 1.0, 3), "y": (0.0, 1.0, 4)})
    nb = g.neighbours()
    idx = np.arange(12).reshape(3, 4)
    for i in range(3):
        for k in range(4):
            p = idx[i, k]
            want = [
                idx[i - 1, k] if i else -1,
                idx[i + 1, k] if i < 2 else -1,
                idx[i, k - 1] if k else -1,
                idx[i, k + 1] if k < 3 else -1,
            ]
            assert nb[p].tolist() == want
    # the table is symmetric: down then up comes back
    for p in range(12):
        for d, v in enumerate(nb[p]):
            if v >= 0:
                assert nb[v, d ^ 1] == p


def test_hold_forms():
    assert parse_hold({"rz": 1}) == {"rz": 1.0}
    assert parse_hold(["rz=1", "y=2,x=3"]) == {"rz": 1.0, "y": 2.0, "x": 3.0}
    assert parse_hold("rz=0.5") == {"rz": 0.5}
    assert parse_hold(None) == {}
    for bad, key in [
        ("rz", "hold"),
        ("rz=a", "hold.rz"),
        (["rz=1", "rz=2"], "hold"),
        ({"rz": True}, "hold.rz"),
        ({"rz": float("nan")}, "hold.rz"),
    ]:
        with pytest.raises(InputError) as info:
            parse_hold(bad)
        assert info.value.key == key


def test_grid_errors():
    with pytest.raises(NameNotFound) as info:
        make_grid(TASK, SEED, {"z": (0, 1, 2)})
    assert info.value.key == "grid" and info.value.valid == list(TASK)
    with pytest.raises(InputError) as info:
        make_grid(TASK, SEED, {"x": (0, 1, 2)}, hold={"x": 0})
    assert info.value.key == "hold.x"
    with pytest.raises(NameNotFound) as info:
        make_grid(TASK, SEED, {"x": (0, 1, 2)}, hold={"q": 0})
    assert info.value.key == "hold.q"
    for value in [(0, 1), (0, 1, 0), (0, 1, 2.5), (0, 1, True), "0:1:2", (0, "a", 2)]:
        with pytest.raises(InputError) as info:
            make_grid(TASK, SEED, {"x": value})
        assert info.value.key == "grid.x"
    with pytest.raises(InputError) as info:
        make_grid(TASK, SEED, {})
    assert info.value.key == "grid"
    with pytest.raises(InputError) as info:
        make_grid(TASK, SEED, {"x": (0, 1, 3000), "y": (0, 1, 3000)})
    assert info.value.key == "grid"
