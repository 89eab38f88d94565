"""Static pages of a mechanism: one configuration, or an animated path, written whole or
not at all. The page opens offline: meshcat's JavaScript and every mesh are inlined."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .scene import Scene

__all__ = ["export_html", "export_path_html", "export_trajectory_html"]


def export_html(
    mech, q: Any, path: str | Path, tau: Any = None, wrench: Any = None, **scene_kw: Any
) -> Path:
    """Write the static page of the mechanism at one configuration.

    The page opens offline (meshcat's JavaScript and every mesh are inlined) and is written
    whole or not at all.

    Args:
        mech: the mechanism.
        q: (nq,) configuration, or None for the seed q0.
        path: the HTML file to write.
        tau: (n_actuated,) actuator torques [N·m or N], shown as colours and an overlay.
        wrench: end-effector wrench in ``mech.wrench_components`` [N, N·m].
        **scene_kw: passed to :class:`Scene` (package_dirs, plane_normal, ...).

    Returns:
        The path written.
    """
    scene = Scene(mech, **scene_kw)
    scene.draw(q, tau=tau, wrench=wrench)
    return scene.save_html(path)


def export_path_html(
    mech,
    Q: Any,
    path: str | Path,
    taus: Any = None,
    wrench: Any = None,
    fps: float = 30,
    **scene_kw: Any,
) -> Path:
    """Write the static page of an animated path.

    Args:
        mech: the mechanism.
        Q: (N, nq) configurations, e.g. from ``mech.ik_path(poses)``.
        path: the HTML file to write.
        taus: (N, n_actuated) torques along the path [N·m or N] (colours and overlay,
            frame by frame).
        wrench: (m,) or (N, m) end-effector wrench [N, N·m].
        fps: frames per second.
        **scene_kw: passed to :class:`Scene`.

    Returns:
        The path written.
    """
    scene = Scene(mech, **scene_kw)
    scene.animate(Q, taus=taus, wrench=wrench, fps=fps)
    return scene.save_html(path)


def export_trajectory_html(
    mech, Q: Any, taus: Any, wrench: Any, path: str | Path, *, fps: float = 30, **scene_kw: Any
) -> Path:
    """The ``trajectory --html FILE`` page: :func:`export_path_html` with its arguments in
    the order the trajectory command has them.

    Args:
        mech: the mechanism.
        Q: (N, nq) configurations along the trajectory.
        taus: (N, n_actuated) torques [N·m or N], or None.
        wrench: (m,) or (N, m) end-effector wrench [N, N·m], or None.
        path: the HTML file to write (whole or not at all).
        fps: frames per second of the animation.
        **scene_kw: passed to :class:`Scene`.

    Returns:
        The path written.
    """
    return export_path_html(mech, Q, path, taus=taus, wrench=wrench, fps=fps, **scene_kw)
