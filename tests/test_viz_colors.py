"""pkmtorque.viz.colors: the torque shares and their colour map."""

from __future__ import annotations

import numpy as np
import pytest

from pkmtorque import viz
from pkmtorque.errors import ShapeError
from pkmtorque.viz.colors import css_color, hex_color


def test_torque_shares_and_colours():
    s = viz.torque_shares([0.5, -1.0, 0.0, 0.25])
    assert np.allclose(s, [0.5, 1.0, 0.0, 0.25])
    assert np.allclose(viz.torque_shares(np.zeros(3)), 0.0)
    c = viz.share_colors([0.0, 1.0])
    assert c[0][2] > 0.9 and c[0][0] < 0.2  # blue
    assert c[1][0] > 0.9 and c[1][2] < 0.2  # red
    with pytest.raises(ShapeError):
        viz.torque_shares([np.nan, 1.0])


def test_shares_per_frame_and_colour_codes():
    s = viz.torque_shares([[2.0, -1.0], [0.0, 0.0]])
    assert np.allclose(s, [[1.0, 0.5], [0.0, 0.0]])
    assert hex_color((1.0, 0.5, 0.0)) == 0xFF8000
    assert hex_color((2.0, -1.0, 0.0)) == 0xFF0000  # clipped
    assert css_color((0.0, 0.0, 1.0)) == "#0000ff"
