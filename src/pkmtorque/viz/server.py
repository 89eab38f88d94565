"""The live viewer: meshcat's server on localhost, owned by the caller that started it."""

from __future__ import annotations

import contextlib
import io
from typing import Any

from ..errors import PkmError
from .scene import Scene, import_meshcat

__all__ = ["LiveViewer", "serve"]


class LiveViewer:
    """A mechanism shown by a meshcat server on localhost; :meth:`stop` ends the server.

    Made by :func:`serve`. Also a context manager (``with viz.serve(mech) as viewer:``) that
    stops the server on leaving.

    Attributes:
        scene: the :class:`~pkmtorque.viz.Scene` drawn into the server (draw or animate
            it again to update the page).
        url: the viewer's page, e.g. ``http://127.0.0.1:7000/static/``.
    """

    def __init__(self, scene: Scene):
        self.scene = scene
        self.url: str = scene.vis.url()

    @property
    def running(self) -> bool:
        """Whether the server process this viewer started is still alive (False for a
        server it did not start)."""
        proc = getattr(self.scene.vis.window, "server_proc", None)
        return proc is not None and proc.poll() is None

    def stop(self) -> None:
        """Close the connection and end the server process if this viewer started it
        (again: nothing)."""
        _stop_window(self.scene.vis.window)

    def __enter__(self) -> LiveViewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def __repr__(self) -> str:
        state = "running" if self.running else "stopped"
        return f"LiveViewer({self.url!r}, {state})"


def _stop_window(window) -> None:
    proc = getattr(window, "server_proc", None)
    with contextlib.suppress(Exception):
        window.zmq_socket.close(linger=0)
    if proc is not None and proc.poll() is None:
        proc.kill()
        with contextlib.suppress(Exception):
            proc.wait(timeout=10)


def serve(
    mech,
    q: Any = None,
    tau: Any = None,
    wrench: Any = None,
    *,
    Q: Any = None,
    taus: Any = None,
    fps: float = 30,
    zmq_url: str | None = None,
    **scene_kw: Any,
) -> LiveViewer:
    """Start meshcat's live server on localhost and draw the mechanism into it.

    The server is a child process listening on 127.0.0.1 (ZeroMQ from 6000, HTTP from
    7000); it lives until the returned viewer's :meth:`LiveViewer.stop` or the end of this
    Python process.

    Args:
        mech: the mechanism.
        q: (nq,) configuration (default q0), when no path ``Q`` is given.
        tau: (n_actuated,) torques [N·m or N] for ``q``.
        wrench: end-effector wrench [N, N·m].
        Q: (N, nq) configurations to animate instead.
        taus: (N, n_actuated) torques along ``Q``.
        fps: frames per second of the animation.
        zmq_url: an already running meshcat server to draw into (none is started).
        **scene_kw: passed to :class:`~pkmtorque.viz.Scene`.

    Returns:
        The :class:`LiveViewer`: its ``url`` is the page to open; stop it when done.

    Raises:
        PkmError: the server could not be started.
    """
    meshcat = import_meshcat()
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            vis = meshcat.Visualizer(zmq_url=zmq_url)
    except Exception as exc:
        raise PkmError(f"could not start the meshcat server: {exc}") from None
    try:
        scene = Scene(mech, vis, **scene_kw)
        if Q is not None:
            scene.animate(Q, taus=taus, wrench=wrench, fps=fps)
        else:
            scene.draw(q, tau=tau, wrench=wrench)
    except BaseException:
        _stop_window(vis.window)
        raise
    return LiveViewer(scene)
