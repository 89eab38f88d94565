"""Figures of the design tools (matplotlib, Agg; PNG, PDF or SVG by the file's suffix).

* :func:`figure_capability`: the available wrench set at one pose: a polygon (m = 2), or a
  3-D polytope (m = 3) beside its section through the load at zero extra moment (the forces
  available), with the load and the force-radius disc;
* :func:`figure_workspace`: heat maps of a workspace map (peak effort, force radius, sigma_min)
  over a 2-D grid, or profiles over a 1-D one, with the unreachable region shown;
* :func:`figure_layouts`: the min-max peak of every actuation layout, singular ones flagged.

Each returns a :class:`matplotlib.figure.Figure` built without pyplot; write it with
:func:`pkmtorque.plots.save_figure` (whole or not at all). matplotlib is imported inside.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from .errors import InputError

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from .design import Capability, WorkspaceMap
    from .design.layouts import LayoutStudy

__all__ = ["figure_capability", "figure_workspace", "figure_layouts", "component_unit"]

_DPI = 120
_UNREACHABLE = "#d9d9d9"
_UNHELD = "#fcbba1"


def _figure(width: float, height: float) -> Figure:
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), dpi=_DPI, layout="constrained")


def component_unit(name: str) -> str:
    """The unit of a wrench component (``fx`` -> N, ``mz`` -> N·m) or task coordinate."""
    if name.startswith("f"):
        return "N"
    if name.startswith("m"):
        return "N·m"
    return "rad" if name.startswith("r") else "m"


def _label(name: str) -> str:
    return f"{name} [{component_unit(name)}]"


def _section(cap: Capability, rows: list[int]) -> np.ndarray | None:
    """The polygon of the set's section through the offset spanned by two rows (the other
    components at the offset's values), counter-clockwise; ``None`` if empty or flat."""
    from scipy.spatial import HalfspaceIntersection

    hh, b = cap.facets
    other = [k for k in range(cap.m) if k not in rows]
    o = cap.offset
    rhs = b - hh[:, other] @ o[other]
    a2 = hh[:, rows]
    keep = np.linalg.norm(a2, axis=1) > 1e-12
    if np.any(rhs[~keep] < -1e-12):
        return None
    r, _ = cap.radius(rows)
    if not np.isfinite(r) or r <= 0:
        return None
    try:
        hs = HalfspaceIntersection(np.c_[a2[keep], -rhs[keep]], o[rows])
    except Exception:  # qhull: degenerate section
        return None
    pts = hs.intersections
    c = pts.mean(axis=0)
    return pts[np.argsort(np.arctan2(pts[:, 1] - c[1], pts[:, 0] - c[0]))]


def _disc(ax, centre, radius, label: str) -> None:
    t = np.linspace(0, 2 * np.pi, 181)
    ax.plot(
        centre[0] + radius * np.cos(t),
        centre[1] + radius * np.sin(t),
        "--",
        color="black",
        lw=1.0,
        label=label,
    )


def figure_capability(
    cap: Capability,
    *,
    title: str = "",
) -> Figure:
    """The available wrench set at one configuration (m = 2 or 3), with the load.

    Args:
        cap: an unbatched :class:`~pkmtorque.design.Capability` with ``components``.
        title: the figure's title.

    Raises:
        InputError: a batch, m outside 2..3, no component names.
    """
    if cap.batched or cap.m not in (2, 3) or cap.components is None:
        raise InputError(
            "the capability figure draws one configuration of 2 or 3 named wrench components",
            key="capability",
        )
    comps = cap.components
    o = cap.offset
    forces = [k for k, c in enumerate(comps) if c.startswith("f")]
    if cap.m == 2:
        fig = _figure(5.6, 5.0)
        ax = fig.subplots()
        v = cap.vertices
        ax.fill(
            v[:, 0],
            v[:, 1],
            color="#9ecae1",
            alpha=0.6,
            ec="#08519c",
            lw=1.5,
            label="available wrenches",
        )
        _load_and_radius(ax, cap, [0, 1], forces)
        ax.set_xlabel(_label(comps[0]))
        ax.set_ylabel(_label(comps[1]))
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    else:
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection

        fig = _figure(11.0, 5.0)
        ax3 = fig.add_subplot(1, 2, 1, projection="3d")
        faces = cap.faces()
        ax3.add_collection3d(
            Poly3DCollection(faces, facecolor="#9ecae1", edgecolor="#08519c", alpha=0.35, lw=0.6)
        )
        v = cap.vertices
        lo, hi = v.min(axis=0), v.max(axis=0)
        pad = 0.05 * (hi - lo)
        ax3.set_xlim(lo[0] - pad[0], hi[0] + pad[0])
        ax3.set_ylim(lo[1] - pad[1], hi[1] + pad[1])
        ax3.set_zlim(lo[2] - pad[2], hi[2] + pad[2])
        ax3.scatter([o[0]], [o[1]], [o[2]], color="crimson", s=30, label="load held")
        ax3.set_xlabel(_label(comps[0]))
        ax3.set_ylabel(_label(comps[1]))
        ax3.set_zlabel(_label(comps[2]))
        ax3.set_title("available wrench set (zonotope)", fontsize=10)
        ax3.legend(fontsize=8, loc="upper left")
        ax = fig.add_subplot(1, 2, 2)
        rows = forces[:2] if len(forces) >= 2 else [0, 1]
        poly = _section(cap, rows)
        fixed = [comps[k] for k in range(3) if k not in rows][0]
        k_fixed = comps.index(fixed)
        if poly is not None:
            closed = np.vstack([poly, poly[:1]])
            ax.fill(
                closed[:, 0],
                closed[:, 1],
                color="#9ecae1",
                alpha=0.6,
                ec="#08519c",
                lw=1.5,
                label=f"available at {fixed} = {o[k_fixed]:.4g} {component_unit(fixed)}",
            )
        else:
            ax.text(0.5, 0.5, "the load is outside the set", transform=ax.transAxes, ha="center")
        _load_and_radius(ax, cap, rows, forces)
        ax.set_xlabel(_label(comps[rows[0]]))
        ax.set_ylabel(_label(comps[rows[1]]))
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, alpha=0.3)
        ax.set_title(f"section through the load ({fixed} held)", fontsize=10)
        ax.legend(fontsize=8, loc="best")
    if title:
        fig.suptitle(title)
    return fig


def _load_and_radius(ax, cap: Capability, rows: list[int], forces: list[int]) -> None:
    o = cap.offset
    ax.plot([o[rows[0]]], [o[rows[1]]], "o", color="crimson", label="load held")
    if len(forces) and set(rows) <= set(forces):
        r, d = cap.radius(forces)
        if np.isfinite(r) and r > 0:
            _disc(ax, o[rows], r, f"force radius {r:.4g} N")
            tip = o + r * d
            ax.annotate(
                "",
                xy=(tip[rows[0]], tip[rows[1]]),
                xytext=(o[rows[0]], o[rows[1]]),
                arrowprops={"arrowstyle": "->", "color": "crimson"},
            )


# ---------------------------------------------------------------------------------- workspace
def _quantities(ws: WorkspaceMap) -> list[tuple[str, np.ndarray, str, str]]:
    """(attribute, values, colour-bar label, colour map) of the panels to draw."""
    out = []
    if ws.wrench is not None:
        out.append(("max_abs", ws.max_abs, f"peak |tau| ({ws.method}) [{ws.unit}]", "viridis"))
    if np.isfinite(ws.force_radius).any():
        out.append(("force_radius", ws.force_radius, "force radius [N]", "magma"))
    out.append(("sigma_min", ws.sigma_min, "sigma_min of j [mixed units], log scale", "cividis"))
    return out


def figure_workspace(ws: WorkspaceMap, *, title: str = "") -> Figure:
    """Heat maps (2-D grid) or profiles (1-D grid) of a workspace map.

    Unreachable points are drawn grey and hatched, reachable points where the bounds cannot
    hold the load salmon (in the panels of the peak effort and the force radius), singular
    ones marked ``x``; sigma_min on a logarithmic scale.

    Raises:
        InputError: a grid of more than 2 swept coordinates.
    """
    from matplotlib.colors import LogNorm
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    g = ws.grid
    if len(g.names) > 2:
        raise InputError(
            f"the workspace figure draws 1-D or 2-D grids, not {len(g.names)}-D", key="grid"
        )
    panels = _quantities(ws)
    fig = _figure(4.6 * len(panels) + 0.6, 4.4)
    axes = np.atleast_1d(fig.subplots(1, len(panels)))
    unheld = ws.regular & ~ws.feasible if ws.wrench is not None else np.zeros(len(ws), bool)
    handles = [
        Patch(
            facecolor=_UNREACHABLE,
            hatch="///",
            edgecolor="#969696",
            label="unreachable in the seed's working mode",
        )
    ]
    if unheld.any():
        handles.append(Patch(facecolor=_UNHELD, label="the bounds cannot hold the load"))
    if ws.singular.any():
        handles.append(Line2D([], [], marker="x", ls="", color="red", label="singular j"))
    for ax, (what, vals, label, cmap) in zip(axes, panels):
        marks = [(~ws.reachable, _UNREACHABLE)]
        if what != "sigma_min":
            marks.append((unheld, _UNHELD))
        if len(g.names) == 1:
            x = g.axes[0]
            ax.plot(x, vals, color="#08519c", lw=1.5)
            for mask, colour in marks:
                for k in np.flatnonzero(mask):
                    ax.axvspan(x[k] - _half(x, k), x[k] + _half(x, k), color=colour, lw=0)
            ax.set_xlabel(_label(g.names[0]))
            ax.set_ylabel(label)
            if what == "sigma_min" and np.nanmin(vals, initial=np.inf) > 0:
                ax.set_yscale("log")
            ax.grid(True, alpha=0.3)
            continue
        x, y = g.axes
        ex, ey = _edges(x), _edges(y)
        z = np.ma.masked_invalid(ws.reshape(vals).T)
        norm = None
        if what == "sigma_min" and z.count() and z.min() > 0:
            norm = LogNorm(vmin=float(z.min()), vmax=float(z.max()))
        ax.set_facecolor("white")
        for mask, colour in marks:
            m = np.ma.masked_equal(ws.reshape(mask).T.astype(float), 0)
            ax.pcolormesh(ex, ey, m, cmap=_flat(colour), shading="flat", vmin=0, vmax=1)
        mesh = ax.pcolormesh(ex, ey, z, cmap=cmap, norm=norm, shading="flat")
        un = ws.reshape(~ws.reachable).T.astype(float)
        ax.contourf(
            x, y, np.ma.masked_equal(un, 0), levels=[0.5, 1.5], colors="none", hatches=["///"]
        )
        cb = fig.colorbar(mesh, ax=ax, shrink=0.85)
        cb.set_label(label)
        sing = np.flatnonzero(ws.singular)
        if sing.size:
            ax.plot(
                ws.poses[sing, ws.task.index(g.names[0])],
                ws.poses[sing, ws.task.index(g.names[1])],
                "x",
                color="red",
                ms=4,
            )
        ax.set_xlabel(_label(g.names[0]))
        ax.set_ylabel(_label(g.names[1]))
        ax.set_aspect("equal" if _same_unit(g.names) else "auto")
    fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), fontsize=9)
    held = ", ".join(f"{n} = {v:.4g} {component_unit(n)}" for n, v in g.held.items())
    fig.suptitle((title or ws.name) + (f" (held: {held})" if held else ""))
    return fig


def _flat(colour: str):
    """A one-colour colour map."""
    from matplotlib.colors import ListedColormap

    return ListedColormap([colour])


def _same_unit(names: Sequence[str]) -> bool:
    return len({component_unit(n) for n in names}) == 1


def _edges(x: np.ndarray) -> np.ndarray:
    """Cell edges around grid values (for pcolormesh)."""
    if len(x) == 1:
        return np.array([x[0] - 0.5, x[0] + 0.5])
    mid = (x[1:] + x[:-1]) / 2
    return np.concatenate([[2 * x[0] - mid[0]], mid, [2 * x[-1] - mid[-1]]])


def _half(x: np.ndarray, k: int) -> float:
    return 0.5 * (x[1] - x[0]) if len(x) > 1 else 0.5


# ---------------------------------------------------------------------------------- layouts
def figure_layouts(study: LayoutStudy, *, title: str = "") -> Figure:
    """The min-max peak (smallest uniform rating) of every layout, best first; singular
    layouts drawn as hatched stubs."""
    lays = study.layouts
    fig = _figure(7.5, 1.2 + 0.38 * max(len(lays), 1))
    ax = fig.subplots()
    names = [", ".join(lay.actuated) for lay in lays]
    vals = [lay.max_abs if lay.max_abs is not None else 0.0 for lay in lays]
    top = max([v for v in vals if v > 0] or [1.0])
    y = np.arange(len(lays))[::-1]
    for yi, lay, v in zip(y, lays, vals):
        if lay.singular:
            ax.barh(yi, top * 0.03, color="white", edgecolor="red", hatch="xx")
            ax.text(top * 0.04, yi, "singular", va="center", fontsize=8, color="red")
        else:
            ax.barh(yi, v, color="#4292c6" if yi != y[0] else "#08519c", edgecolor="black")
            ax.text(v, yi, f" {v:.4g}", va="center", fontsize=8)
    ax.set_yticks(y, names)
    ax.set_xlim(0, top * 1.18)
    ax.set_xlabel(
        f"min-max peak over the {study.region.get('kind', 'path')} "
        f"(smallest uniform rating) [{study.unit}]"
    )
    ax.set_ylabel("actuated joints")
    ax.grid(True, axis="x", alpha=0.3)
    ax.set_title(title or f"{study.name}: {study.count} of {', '.join(study.candidates)}")
    return fig
