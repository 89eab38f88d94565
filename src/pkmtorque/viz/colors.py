"""The viewer's palette and the torque colour map (blue for an idle actuator, red for the one
at the peak torque)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ..errors import ShapeError

__all__ = [
    "torque_shares",
    "share_colors",
    "hex_color",
    "css_color",
    "BLUE",
    "RED",
    "C_JOINT",
    "C_LINK",
    "C_ACTUATOR",
    "C_LOOP",
    "C_WRENCH",
    "C_DEFAULT_VISUAL",
    "C_FLOOR",
    "C_BACKGROUND_TOP",
    "C_BACKGROUND_BOTTOM",
    "TRIAD",
    "LOOP_OPACITY",
]

#: joints (not actuated) of the skeleton
C_JOINT = (0.22, 0.22, 0.25)
#: links of the skeleton
C_LINK = (0.55, 0.57, 0.62)
#: actuators when no torques are given
C_ACTUATOR = (1.0, 0.55, 0.0)
#: loop closures (translucent, :data:`LOOP_OPACITY`)
C_LOOP = (0.1, 0.78, 0.25)
#: the wrench arrow
C_WRENCH = (0.85, 0.05, 0.8)
#: a URDF visual without a colour (RGBA)
C_DEFAULT_VISUAL = (0.7, 0.7, 0.72, 1.0)
#: the floor's grid lines (0xRRGGBB)
C_FLOOR = 0x8A8F99
#: the background gradient, top and bottom
C_BACKGROUND_TOP = (0.99, 0.99, 1.0)
C_BACKGROUND_BOTTOM = (0.80, 0.84, 0.90)
#: the end-effector triad's x, y, z axes
TRIAD = ((0.9, 0.1, 0.1), (0.1, 0.75, 0.1), (0.1, 0.2, 0.95))
#: share 0 and share 1 of the torque colour map
BLUE = np.array([0.13, 0.33, 1.0])
RED = np.array([0.95, 0.08, 0.08])
LOOP_OPACITY = 0.55


def torque_shares(tau: Any) -> np.ndarray:
    """Each actuator's share of the peak torque, ``|tau_i| / max_k |tau_k|``.

    Args:
        tau: (n,) torques [N·m or N], or (N, n) for N frames (each row on its own peak).

    Returns:
        Shares in [0, 1], same shape (zeros where every torque is zero).

    Raises:
        ShapeError: NaN or infinite torques.
    """
    t = np.abs(np.asarray(tau, dtype=float))
    if not np.all(np.isfinite(t)):
        raise ShapeError("torques hold NaN or infinite values")
    peak = t.max(axis=-1, keepdims=True) if t.size else np.zeros(t.shape[:-1] + (1,))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(peak > 0, t / np.where(peak > 0, peak, 1.0), 0.0)


def share_colors(shares: Any) -> np.ndarray:
    """The blue -> red colour map: share 0 blue, 1 red (linear in RGB).

    Args:
        shares: values in [0, 1] (clipped), any shape.

    Returns:
        RGB in [0, 1], shape ``shares.shape + (3,)``.
    """
    s = np.clip(np.asarray(shares, dtype=float), 0.0, 1.0)[..., None]
    return (1.0 - s) * BLUE + s * RED


def hex_color(rgb: Sequence[float]) -> int:
    """An RGB colour in [0, 1] as meshcat's integer 0xRRGGBB (clipped)."""
    r, g, b = (int(round(255 * min(max(float(c), 0.0), 1.0))) for c in rgb[:3])
    return (r << 16) | (g << 8) | b


def css_color(rgb: Sequence[float]) -> str:
    """An RGB colour in [0, 1] as CSS ``#rrggbb``."""
    return f"#{hex_color(rgb):06x}"
