"""A mechanism drawn in a meshcat viewer, at one configuration or along a path."""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from ..errors import InputError, MissingDependency, ShapeError
from .camera import FOV, Camera, frame_camera, plane_normal
from .colors import (
    BLUE,
    C_BACKGROUND_BOTTOM,
    C_BACKGROUND_TOP,
    RED,
    css_color,
    share_colors,
    torque_shares,
)
from .drawing import (
    L_ARROW,
    L_TRIAD,
    R_LOOP,
    draw_floor,
    draw_mechanism,
    draw_wrench_arrow,
    marker_scale,
    node_paths,
    unit,
    wrench_transform,
)
from .page import add_overlay
from .recorder import Recorder
from .visuals import Visual, urdf_visuals, visual_corners

__all__ = ["Scene", "import_meshcat"]


def import_meshcat():
    """meshcat, without the deprecation warning its server module gives on import.

    Raises:
        MissingDependency: meshcat is not installed.
    """
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)
            import meshcat
    except ImportError:
        raise MissingDependency("the 3D viewer needs meshcat: pip install meshcat") from None
    return meshcat


def _significant(x: np.ndarray, digits: int = 6) -> np.ndarray:
    """x rounded to some significant digits (the overlay shows 3 or 4)."""
    x = np.asarray(x, dtype=float)
    with np.errstate(divide="ignore"):
        mag = np.where(x != 0, np.floor(np.log10(np.abs(np.where(x != 0, x, 1.0)))), 0.0)
    scale = 10.0 ** (digits - 1 - mag)
    return np.round(x * scale) / scale


class Scene:
    """A mechanism drawn in a meshcat viewer.

    Args:
        mech: the mechanism.
        viewer: a ``meshcat.Visualizer`` (e.g. one connected to a live server); default: an
            offline recorder whose static page :meth:`html` gives.
        package_dirs: folders for ``package://NAME/...`` meshes.
        plane_normal: the normal of the plane the mechanism moves in (viewed along it);
            default: detected from the joint twists, a three-quarter view if not planar.
        strict_meshes: raise :class:`~pkmtorque.errors.MechanismFileError` on a missing mesh
            instead of warning (:class:`~pkmtorque.viz.VizWarning`) and drawing that link as
            a skeleton.
        aspect: width / height of the view the camera is framed for.
        fill: fraction of the view's half-width or half-height the mechanism fills.
        fov: the camera's vertical field of view [deg].
        urdf: the URDF whose visuals to draw (default: the mechanism's own model file; for a
            mechanism built in code).

    Raises:
        MissingDependency: meshcat (or yourdfpy) is not installed.
        MechanismFileError: unreadable URDF; a missing mesh with ``strict_meshes``.
    """

    def __init__(
        self,
        mech,
        viewer=None,
        *,
        package_dirs: Iterable[str | Path] = (),
        plane_normal: Sequence[float] | None = None,
        strict_meshes: bool = False,
        aspect: float = 4 / 3,
        fill: float = 0.8,
        fov: float = FOV,
        urdf: str | Path | None = None,
    ):
        meshcat = import_meshcat()
        self.mech = mech
        self.model = mech.model
        self.data = self.model.createData()
        self.vis = viewer if viewer is not None else meshcat.Visualizer(window=Recorder())
        self.root = self.vis["pkmtorque"]
        self.aspect = float(aspect)
        self.fill = float(fill)
        self.fov = float(fov)
        self.camera: Camera | None = None
        self._normal = None
        if plane_normal is not None:
            n = np.asarray(plane_normal, dtype=float).ravel()
            if n.shape != (3,) or not np.all(np.isfinite(n)) or np.linalg.norm(n) == 0:
                raise InputError(
                    f"plane_normal: expected 3 finite numbers, not all zero, got {list(n)}"
                )
            self._normal = n / np.linalg.norm(n)
        self._visuals: dict[str, list[Visual]] = {}
        spec = getattr(mech, "spec", None)
        model_file = getattr(spec, "model_file", None) if spec is not None else None
        fmt = getattr(spec, "model_format", "urdf") if spec is not None else "urdf"
        if urdf is not None:
            if not Path(urdf).is_file():
                raise InputError(f"{urdf}: no such URDF file")
            model_file, fmt = Path(urdf), "urdf"
        parts = getattr(spec, "parts", ()) if urdf is None else ()
        if parts:  # a mechanism composed of several URDFs: each part's visuals, prefixed
            for part in parts:
                found = urdf_visuals(part.file, package_dirs, strict=strict_meshes)
                self._visuals.update({part.prefix + link: v for link, v in found.items()})
        elif model_file is not None and fmt == "urdf" and Path(model_file).is_file():
            xacro = getattr(spec, "xacro", None) if urdf is None else None
            xml = xacro.xml if xacro is not None else None
            self._visuals = urdf_visuals(model_file, package_dirs, strict=strict_meshes, xml=xml)
        self._corners: list[tuple[int, np.ndarray, np.ndarray]] | None = None
        self._built = False
        self._size = 1.0
        self._act_paths: list[str] = []
        self._link_paths: list[list[tuple[str, float]]] = []
        self._anim_fps: float | None = None
        self._overlay: dict[str, Any] | None = None
        self._has_wrench = False
        self._units = [unit(self.model.joints[j].shortname()) for j in mech.actuator_joints]
        self._style()

    # ---------------------------------------------------------------- read-only state
    @property
    def visual_links(self) -> tuple[str, ...]:
        """The links drawn from their URDF visuals (the others as a skeleton)."""
        return tuple(self._visuals)

    @property
    def size(self) -> float:
        """The mechanism's size, its bounding-box diagonal when first drawn [m]: the length
        the markers, the triad and the wrench arrow are fractions of."""
        return self._size

    @property
    def actuator_paths(self) -> tuple[str, ...]:
        """Each actuator's node (relative to the visualizer's root), in ``mech.actuated``
        order; empty before the first :meth:`draw` or :meth:`animate`."""
        return tuple(self._act_paths)

    @property
    def url(self) -> str | None:
        """The live viewer's URL (None for an offline scene)."""
        return getattr(self.vis.window, "web_url", None)

    # ---------------------------------------------------------------- inputs
    def _placements(self, q: np.ndarray) -> tuple[list[np.ndarray], list[np.ndarray]]:
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        return (
            [m.homogeneous.copy() for m in self.data.oMi],
            [m.homogeneous.copy() for m in self.data.oMf],
        )

    def _configs(self, Q: Any) -> np.ndarray:
        Q = np.asarray(Q, dtype=float)
        if Q.ndim == 1:
            Q = Q[None]
        if Q.ndim != 2 or Q.shape[1] != self.model.nq or not len(Q):
            raise ShapeError(
                f"expected configurations of shape (N, {self.model.nq}), got {Q.shape}"
            )
        if not np.all(np.isfinite(Q)):
            raise ShapeError("configurations hold NaN or infinite values")
        return Q

    def _forces(self, wrench: Any, n_frames: int) -> np.ndarray | None:
        """(N, 3) force parts of the wrench [N] (world axes), or None."""
        if wrench is None:
            return None
        comps = tuple(self.mech.wrench_components)
        w = np.asarray(wrench, dtype=float)
        if w.ndim == 1:
            w = np.broadcast_to(w, (n_frames, w.size))
        if w.ndim != 2 or w.shape != (n_frames, len(comps)):
            raise ShapeError(
                f"wrench: expected {len(comps)} values ({', '.join(comps)}) or "
                f"({n_frames}, {len(comps)}), got shape {np.shape(wrench)}"
            )
        if not np.all(np.isfinite(w)):
            raise ShapeError("wrench holds NaN or infinite values")
        f = np.zeros((n_frames, 3))
        for k, c in enumerate(comps):
            if c in ("fx", "fy", "fz"):
                f[:, "xyz".index(c[1])] = w[:, k]
        if self.mech.ee_fid is None:
            raise InputError("wrench: the mechanism has no end-effector to apply it to")
        return f

    def _torques(self, tau: Any, n_frames: int) -> np.ndarray | None:
        if tau is None:
            return None
        n = len(self.mech.actuated)
        t = np.asarray(tau, dtype=float)
        if t.ndim == 1:
            t = np.broadcast_to(t, (n_frames, t.size))
        if t.ndim != 2 or t.shape != (n_frames, n):
            raise ShapeError(
                f"tau: expected {n} values ({', '.join(self.mech.actuated)}) or "
                f"({n_frames}, {n}), got shape {np.shape(tau)}"
            )
        if not np.all(np.isfinite(t)):
            raise ShapeError("tau holds NaN or infinite values")
        return np.array(t)

    def _points(self, Q: np.ndarray) -> np.ndarray:
        """Every frame origin and visual bounding-box corner over the configurations [m]."""
        model = self.model
        if self._corners is None:
            self._corners = []
            for f in model.frames:
                for v in self._visuals.get(f.name, []) if f.type == pin.FrameType.BODY else []:
                    c = visual_corners(v)
                    if c is not None:
                        fid = model.getFrameId(f.name, pin.FrameType.BODY)
                        self._corners.append((fid, v.origin, c))
        pts = []
        for q in Q:
            omi, omf = self._placements(q)
            pts.append(np.array([m[:3, 3] for m in omi[1:]] + [m[:3, 3] for m in omf]))
            for fid, origin, c in self._corners:
                t = omf[fid] @ origin
                pts.append(c @ t[:3, :3].T + t[:3, 3])
        return np.vstack(pts)

    # ---------------------------------------------------------------- set-up
    def _style(self) -> None:
        vis = self.vis
        vis["/Background"].set_property("top_color", list(C_BACKGROUND_TOP))
        vis["/Background"].set_property("bottom_color", list(C_BACKGROUND_BOTTOM))

    def frame(self, Q: Any, *, wrench: Any = None, overlay: bool = False) -> Camera:
        """Point the camera at the mechanism over configurations (without drawing it).

        Frames every joint and frame origin, the visuals' bounding boxes, the markers, the
        end-effector triad and the wrench arrow.

        Args:
            Q: (nq,) or (N, nq) configurations.
            wrench: the wrench drawn with them (its arrow is framed too).
            overlay: keep the left 30 % of the view free for the torque overlay.

        Returns:
            The :class:`~pkmtorque.viz.Camera` (also in :attr:`camera`).
        """
        import meshcat.geometry as mg
        import meshcat.transformations as tf

        Q = self._configs(Q)
        forces = self._forces(wrench, len(Q))
        pts = self._points(Q)
        size = float(np.linalg.norm(pts.max(axis=0) - pts.min(axis=0))) or 0.1
        if not self._built:
            self._size = size
        L = self._size
        extra = []
        fmax = float(np.linalg.norm(forces, axis=1).max()) if forces is not None else 0.0
        if self.mech.ee_fid is not None:
            for k, q in enumerate(Q):
                _, omf = self._placements(q)
                m = omf[self.mech.ee_fid]
                extra.extend(m[:3, 3] + L_TRIAD * L * m[:3, :3].T)
                if fmax > 0:
                    extra.append(m[:3, 3] + L_ARROW * L * forces[k] / fmax)
        if extra:
            pts = np.vstack([pts, extra])
        normal = self._normal
        if normal is None:
            normal = plane_normal(self.mech, Q)
        cam = frame_camera(
            pts,
            normal,
            aspect=self.aspect,
            fill=self.fill,
            fov=self.fov,
            reserve_left=0.3 if overlay else 0.0,
            margin=R_LOOP * L,
        )
        self.camera = cam
        vis = self.vis
        self.root.set_transform(tf.translation_matrix(-cam.target))
        far = cam.distance + 20 * cam.size
        vis["/Cameras/default/rotated"].set_object(
            mg.PerspectiveCamera(fov=cam.fov, aspect=cam.aspect, near=cam.distance / 100, far=far)
        )
        vis["/Cameras/default/rotated/<object>"].set_property("position", cam.meshcat_position())
        vis["/Axes"].set_property("visible", False)
        # meshcat's grid is 20 m wide, lying through the origin: a floor of our own instead,
        # sized on the mechanism, under it (none for a planar view, it would cross it)
        vis["/Grid"].set_property("visible", False)
        if not cam.planar:
            draw_floor(self.root, cam)
        return cam

    def _build(self, Q: np.ndarray) -> None:
        if not self._built:
            drawn = draw_mechanism(self.vis, self.mech, self._visuals, self._size, Q)
            self._act_paths = list(drawn.markers)
            self._link_paths = [list(p) for p in drawn.links]
            self._built = True

    def _ensure_wrench_arrow(self) -> None:
        if not self._has_wrench:
            draw_wrench_arrow(self.root, self._size, marker_scale(self.model, self._size))
            self._has_wrench = True

    def _wrench_transform(self, omf: list[np.ndarray], f: np.ndarray, fmax: float) -> np.ndarray:
        return wrench_transform(omf[self.mech.ee_fid][:3, 3], f, fmax)

    # ---------------------------------------------------------------- drawing
    def draw(self, q: Any = None, tau: Any = None, wrench: Any = None) -> Scene:
        """Draw the mechanism at one configuration.

        The first call sizes the markers on the mechanism and frames the camera; later ones
        (a live viewer) only move it.

        Args:
            q: (nq,) configuration (default: the seed q0).
            tau: (n_actuated,) actuator torques [N·m or N]: colours each actuator and the
                link it drives by its share of the peak torque.
            wrench: end-effector wrench in the task's components (``mech.wrench_components``,
                e.g. fx, fy, mz) [N, N·m]: its force is drawn as an arrow.

        Returns:
            The scene itself.
        """
        q = self._configs(self.mech.q0 if q is None else q)
        taus = self._torques(tau, 1)
        forces = self._forces(wrench, 1)
        if not self._built:
            self.frame(q, wrench=wrench, overlay=taus is not None)
            self._build(q)
        self._pose(q[0])
        if taus is not None:
            self._color_actuators(share_colors(torque_shares(taus[0])))
        if forces is not None:
            self._ensure_wrench_arrow()
            fmax = float(np.linalg.norm(forces[0]))
            _, omf = self._placements(q[0])
            self.root["wrench"].set_transform(self._wrench_transform(omf, forces[0], fmax))
        self._overlay = self._overlay_data(taus, wrench, 1, fps=1)
        return self

    def _pose(self, q: np.ndarray) -> None:
        omi, _ = self._placements(q)
        for jid, path in enumerate(node_paths(self.model)):
            if jid:
                self.vis[path].set_transform(omi[jid])

    def _color_actuators(self, colors: np.ndarray) -> None:
        """Each actuator's marker and driven link in its share's colour."""
        for k, c in enumerate(colors):
            rgb = [float(x) for x in c[:3]]
            self.vis[f"{self._act_paths[k]}/sphere"].set_property("color", [*rgb, 1.0])
            for path, alpha in self._link_paths[k]:
                self.vis[path].set_property("color", [*rgb, alpha])

    def _colored_nodes(self) -> list[list[str]]:
        """Per actuator, the meshes its colour goes on (the objects under the nodes)."""
        return [
            [f"{self._act_paths[k]}/sphere/<object>"]
            + [f"{path}/<object>" for path, _ in self._link_paths[k]]
            for k in range(len(self._act_paths))
        ]

    def animate(
        self, Q: Any, taus: Any = None, wrench: Any = None, fps: float = 30, loop: bool = True
    ) -> Scene:
        """Animate a path: a meshcat animation, one frame per configuration.

        Args:
            Q: (N, nq) configurations.
            taus: (N, n_actuated) torques along the path [N·m or N] (or one (n,) row): the
                colours of the actuators and of the links they drive change frame by frame.
            wrench: (m,) or (N, m) end-effector wrench [N, N·m].
            fps: frames per second.
            loop: play it over and over (else once).

        Returns:
            The scene itself.
        """
        from meshcat.animation import Animation

        from .three import step_tracks

        if not (isinstance(fps, (int, float)) and math.isfinite(fps) and fps > 0):
            raise InputError(f"fps: expected a positive number, got {fps}")
        Q = self._configs(Q)
        n = len(Q)
        tau_all = self._torques(taus, n)
        forces = self._forces(wrench, n)
        self.frame(Q, wrench=wrench, overlay=tau_all is not None)
        self._build(Q)
        self._pose(Q[0])
        colors = None
        if tau_all is not None:
            colors = np.round(share_colors(torque_shares(tau_all)), 3)
            self._color_actuators(colors[0])
        fmax = float(np.linalg.norm(forces, axis=1).max()) if forces is not None else 0.0
        if forces is not None:
            self._ensure_wrench_arrow()
            _, omf = self._placements(Q[0])
            self.root["wrench"].set_transform(self._wrench_transform(omf, forces[0], fmax))
        anim = Animation(default_framerate=fps)
        paths = node_paths(self.model)
        # frame N repeats frame N - 1, so that every frame lasts 1 / fps, the last one too
        # (a step track would otherwise show it for an instant before looping)
        for k in range(n + 1):
            q = Q[min(k, n - 1)]
            omi, omf = self._placements(q)
            kk = min(k, n - 1)
            with anim.at_frame(self.vis, k) as frame:
                for jid in range(1, self.model.njoints):
                    frame[paths[jid]].set_transform(omi[jid])
                if colors is not None:
                    for nodes, c in zip(self._colored_nodes(), colors[kk], strict=True):
                        for node in nodes:
                            frame[node].set_property("material.color", "color", c.tolist())
                if forces is not None:
                    t = self._wrench_transform(omf, forces[kk], fmax)
                    s = float(np.linalg.norm(t[:3, 0]))
                    r = t.copy()
                    r[:3, :3] /= s
                    frame["pkmtorque/wrench"].set_transform(r)
                    frame["pkmtorque/wrench"].set_property("scale", "vector3", [s, s, s])
        # a colour holds for its frame (three.js would blend it into the next one's)
        step_tracks(anim, "color")
        self.vis.set_animation(anim, play=True, repetitions=10**6 if loop else 1)
        self._anim_fps = float(fps)
        self._overlay = self._overlay_data(tau_all, wrench, n, fps=fps)
        return self

    def _overlay_data(
        self, taus: np.ndarray | None, wrench: Any, n: int, fps: float
    ) -> dict[str, Any] | None:
        if taus is None:
            return None
        shares = torque_shares(taus)
        colors = share_colors(shares)
        peaks = np.abs(taus).max(axis=1)
        w_text: list[str] = []
        if wrench is not None:
            w = np.asarray(wrench, dtype=float)
            rows = np.broadcast_to(w, (n, w.shape[-1])) if w.ndim == 1 else w
            comps = self.mech.wrench_components
            w_text = [
                "wrench " + ", ".join(f"{c} = {v:.4g}" for c, v in zip(comps, row, strict=True))
                for row in (rows[:1] if w.ndim == 1 else rows)
            ]
        unit = self._units[0] if len(set(self._units)) == 1 else ""
        return {
            "title": f"actuator torques [{unit}]" if unit else "actuator torques",
            "unit": unit,
            "names": list(self.mech.actuated),
            "units": self._units,
            "taus": _significant(taus).tolist(),
            "colors": [[css_color(c) for c in row] for row in colors],
            "peaks": _significant(peaks).tolist(),
            "scale": float(peaks.max()) if peaks.size else 0.0,
            "fps": float(fps),
            "wrench": w_text,
            "blue": css_color(BLUE),
            "red": css_color(RED),
        }

    # ---------------------------------------------------------------- output
    def html(self) -> str:
        """meshcat's static page of the scene (self-contained), with the torque overlay.

        An animated page opened as ``page.html#frame=K`` shows frame K (0-based), paused.
        """
        return add_overlay(self.vis.static_html(), self._overlay, self._anim_fps)

    def save_html(self, path: str | Path) -> Path:
        """Write :meth:`html` to a file, whole or not at all.

        Raises:
            InputError: the folder does not exist or cannot be written.
        """
        from ..fileio import write_atomic

        return write_atomic(path, self.html())
