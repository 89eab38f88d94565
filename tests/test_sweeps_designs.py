"""Design enumeration (sweeps/designs.py): the full factorial's order, the Latin hypercube's
strata, seeds."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pkmtorque.errors import InputError
from pkmtorque.sweeps import full_factorial, latin_hypercube


def test_full_factorial_is_itertools_product_in_order():
    levels = {"a": [1, 2, 3], "b": ["x", "y"], "c": [0.5]}
    ds = full_factorial(levels)
    assert len(ds) == 6 and ds.kind == "factorial"
    want = [dict(zip("abc", combo)) for combo in itertools.product(*levels.values())]
    assert list(ds) == want
    assert list(ds) == want  # iterating again gives the same designs
    assert ds.describe() == "full factorial of a (3) x b (2) x c (1)"
    assert ds.to_dict()["levels"] == {"a": [1, 2, 3], "b": ["x", "y"], "c": [0.5]}


@settings(max_examples=40, deadline=None)
@given(
    n=st.integers(1, 60),
    d=st.integers(1, 4),
    seed=st.integers(0, 2**31),
    lows=st.lists(st.floats(-10, 10), min_size=4, max_size=4),
    widths=st.lists(st.floats(1e-3, 5), min_size=4, max_size=4),
)
def test_latin_hypercube_one_design_per_stratum(n, d, seed, lows, widths):
    """Each parameter's range cut into n equal strata holds exactly one design."""
    ranges = {f"p{k}": (lows[k], lows[k] + widths[k]) for k in range(d)}
    ds = latin_hypercube(ranges, n, seed)
    table = np.array([[v[f"p{k}"] for k in range(d)] for v in ds])
    assert table.shape == (n, d)
    for k in range(d):
        lo, hi = ranges[f"p{k}"]
        assert np.all(table[:, k] >= lo) and np.all(table[:, k] <= hi)
        strata = np.floor((table[:, k] - lo) / (hi - lo) * n).clip(0, n - 1).astype(int)
        assert sorted(strata) == list(range(n))


def test_latin_hypercube_is_seeded():
    r = {"a": (0.0, 1.0), "b": (5.0, 6.0)}
    one, two, other = (
        latin_hypercube(r, 20, 7),
        latin_hypercube(r, 20, 7),
        latin_hypercube(r, 20, 8),
    )
    assert list(one) == list(two) and list(one) != list(other)
    assert all(isinstance(v, float) for design in one for v in design.values())
    assert one.describe() == "Latin hypercube of 20 designs in a, b (seed 7)"


@pytest.mark.parametrize(
    "call, key",
    [
        (lambda: full_factorial({}), "parameters"),
        (lambda: full_factorial({"a": []}), "parameters.a"),
        (lambda: latin_hypercube({}, 3), "ranges"),
        (lambda: latin_hypercube({"a": (1.0, 1.0)}, 3), "ranges.a"),
        (lambda: latin_hypercube({"a": (0.0, 1.0)}, 0), "samples"),
    ],
)
def test_errors(call, key):
    with pytest.raises(InputError) as info:
        call()
    assert info.value.key == key
