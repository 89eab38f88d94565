"""Duty figures of the actuators along a timed path: what a motor must be sized for.

For every actuator i, with effort ``tau_i(t)`` [N·m or N] and speed ``qdot_i(t)`` [rad/s or
m/s] over one cycle (a periodic path) or over the path (an open one):

- ``peak``: max |tau_i|; ``rms``: sqrt(1/T ∫ tau_i² dt) (the thermal rating);
- ``peak_speed``: max |qdot_i|; ``peak_power``: max |tau_i qdot_i| [W];
- ``energy``: positive mechanical work ∫ max(tau_i qdot_i, 0) dt [J] (a motor that brakes is
  not assumed to give energy back);
- ``copper``: the copper-loss proxy ∫ tau_i² dt [N²·m²·s or N²·s] (Joule losses are
  R tau²/k_t² for a motor of torque constant k_t and resistance R).

Integrals use the quadrature weights of :class:`~pkmtorque.dynamics.timing.TimeGrid` (the
periodic trapezoid rule on a periodic path). The net work ``sum_i ∫ tau_i qdot_i dt`` is the
same for every distribution of one load (``tau . qdot_act == w . twist``); distributions
differ in how much of it is spent with one actuator driving and another braking.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ShapeError, as_float_array
from .timing import TimeGrid

__all__ = ["Duty", "duty", "DUTY_FIELDS"]

#: the per-actuator figures of a :class:`Duty`, with their units (revolute / prismatic)
DUTY_FIELDS = {
    "peak": ("N·m", "N"),
    "rms": ("N·m", "N"),
    "peak_speed": ("rad/s", "m/s"),
    "peak_power": ("W", "W"),
    "energy": ("J", "J"),
    "copper": ("N²·m²·s", "N²·s"),
}


@dataclass
class Duty:
    """Duty figures of n actuators along one timed path (see the module docstring).

    Attributes:
        actuated: actuator names.
        peak, rms, peak_speed, peak_power, energy, copper: (n,) per actuator.
        net_work: (n,) ∫ tau_i qdot_i dt [J] (positive and negative parts together).
        duration: the time integrated over: one period, or the path's span [s].
        periodic: whether the path is periodic (the figures are per cycle).
    """

    actuated: tuple[str, ...]
    peak: np.ndarray
    rms: np.ndarray
    peak_speed: np.ndarray
    peak_power: np.ndarray
    energy: np.ndarray
    copper: np.ndarray
    net_work: np.ndarray
    duration: float
    periodic: bool

    @property
    def total_energy(self) -> float:
        """Positive work of all actuators together [J]."""
        return float(self.energy.sum())

    @property
    def total_copper(self) -> float:
        """Copper-loss proxy of all actuators together."""
        return float(self.copper.sum())

    def check(self, rtol: float = 1e-9) -> list[str]:
        """Self-check: positive work bounds the net work, RMS at most the peak."""
        problems = []
        tol = rtol * max(1.0, float(np.abs(self.net_work).max(initial=0.0)))
        if np.any(self.energy + tol < self.net_work):
            problems.append("positive work below the net work")
        if np.any(self.rms > self.peak * (1 + rtol) + 1e-300):
            problems.append("RMS above the peak")
        return problems

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: figure -> actuator -> value, plus totals (SI units)."""
        out: dict[str, Any] = {
            name: dict(zip(self.actuated, map(float, getattr(self, name)))) for name in DUTY_FIELDS
        }
        out["max_abs"] = out["peak"]
        out.update(
            net_work=dict(zip(self.actuated, map(float, self.net_work))),
            total_energy=self.total_energy,
            total_copper=self.total_copper,
            duration=self.duration,
            periodic=self.periodic,
        )
        return out


def duty(
    tau: Any, speed: Any, grid: TimeGrid, actuated: tuple[str, ...] | list[str] | None = None
) -> Duty:
    """Duty figures from efforts and speeds along a timed path.

    Args:
        tau: (N, n) actuator efforts [N·m or N].
        speed: (N, n) actuator speeds [rad/s or m/s] (``v[:, mech.actuator_dofs]``).
        grid: the path's times (:func:`pkmtorque.dynamics.time_grid`).
        actuated: the actuator names (default ``a0, a1, ...``).

    Raises:
        ShapeError: shapes that do not match the grid (key ``tau`` or ``speed``).
    """
    t = as_float_array(tau, "tau")
    s = as_float_array(speed, "speed")
    n = len(grid.t)
    if t.ndim != 2 or t.shape[0] != n:
        raise ShapeError(f"expected ({n}, n) efforts, one row per sample, got {t.shape}", key="tau")
    if s.shape != t.shape:
        raise ShapeError(f"expected shape {t.shape} like tau, got {s.shape}", key="speed")
    names = tuple(actuated) if actuated is not None else tuple(f"a{k}" for k in range(t.shape[1]))
    w = grid.weights()[:, None]
    power = t * s
    duration = max(grid.duration, 1e-300)
    return Duty(
        names,
        np.abs(t).max(axis=0),
        np.sqrt((w * t**2).sum(axis=0) / duration),
        np.abs(s).max(axis=0),
        np.abs(power).max(axis=0),
        (w * np.maximum(power, 0.0)).sum(axis=0),
        (w * t**2).sum(axis=0),
        (w * power).sum(axis=0),
        grid.duration,
        grid.periodic,
    )
