"""Figures of the design tools (pkmtorque.plots_design): they draw, with units on the axes
and colour bars, the unreachable region and singular layouts shown."""

from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image

import pkmtorque as pk
from pkmtorque import plots_design
from pkmtorque.design import capability, workspace
from pkmtorque.design.layouts import layouts
from pkmtorque.errors import InputError
from pkmtorque.plots import render_figure


def _labels(fig) -> list[str]:
    out = []
    for ax in fig.axes:
        out += [ax.get_xlabel(), ax.get_ylabel()]
        if hasattr(ax, "get_zlabel"):
            out.append(ax.get_zlabel())
    return [s for s in out if s]


def _png(fig) -> Image.Image:
    img = Image.open(io.BytesIO(render_figure(fig)))
    assert len(set(img.convert("L").getdata())) > 20  # not blank
    return img


@pytest.fixture(scope="module")
def rrr():
    return pk.load("2rrr")


def test_capability_figures_2d_and_3d(rrr):
    j = rrr.actuation_matrix(rrr.q0)
    cap = capability(j, -0.5, 0.5, [-1, -1, 0], components=rrr.wrench_components)
    fig = plots_design.figure_capability(cap, title="t")
    _png(fig)
    labels = _labels(fig)
    assert {"fx [N]", "fy [N]", "mz [N·m]"} <= set(labels)
    text = " ".join(t.get_text() for ax in fig.axes for t in ax.get_legend().get_texts())
    assert f"force radius {cap.force_radius:.4g} N" in text
    planar = capability(
        np.array([[1.0, 0.5, -0.2], [0.1, 1.0, 1.0]]), -1, 1, components=("fx", "fy")
    )
    fig = plots_design.figure_capability(planar)
    _png(fig)
    assert _labels(fig) == ["fx [N]", "fy [N]"]
    for bad in (
        capability(np.eye(4), -1, 1, components=("fx", "fy", "fz", "mx")),
        capability(np.eye(2), -1, 1),
    ):
        with pytest.raises(InputError):
            plots_design.figure_capability(bad)


def test_workspace_heat_maps(rrr):
    ws = workspace(
        rrr, "x=-0.3:0.45:16,y=0.0:0.45:12", hold="rz=0", wrench=[-1, -1, 0], lower=-0.2, upper=0.2
    )
    assert (~ws.reachable).any()
    fig = plots_design.figure_workspace(ws)
    _png(fig)
    labels = _labels(fig)
    assert labels.count("x [m]") == 3 and labels.count("y [m]") == 3
    bars = [ax.get_ylabel() for ax in fig.axes if ax.get_label() == "<colorbar>"]
    assert "peak |tau| (minmax) [N·m]" in bars and "force radius [N]" in bars
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "unreachable in the seed's working mode" in legend
    assert (ws.regular & ~ws.feasible).any() and "the bounds cannot hold the load" in legend
    line = workspace(rrr, {"y": (0.0, 0.45, 10)}, hold={"x": 0.075, "rz": 0.0}, wrench=[0, -1, 0])
    fig = plots_design.figure_workspace(line)
    _png(fig)
    assert "y [m]" in _labels(fig)
    cube = workspace(rrr, {"x": (0.07, 0.08, 2), "y": (0.24, 0.25, 2), "rz": (0, 0.1, 2)})
    with pytest.raises(InputError):
        plots_design.figure_workspace(cube)


def test_layout_bars(rrr):
    t = np.linspace(0, 2 * np.pi, 30, endpoint=False)
    poses = np.c_[0.08 + 0.02 * np.cos(t), 0.25 + 0.02 * np.sin(t), 0 * t]
    st = layouts(rrr, "A,E,C,B,F", 4, poses=poses, wrench=[-1, -1, 0])
    fig = plots_design.figure_layouts(st)
    _png(fig)
    ax = fig.axes[0]
    assert "[N·m]" in ax.get_xlabel()
    ticks = dict(zip(ax.get_yticks(), (t.get_text() for t in ax.get_yticklabels())))
    assert ticks[max(ticks)] == ", ".join(st.layouts[0].actuated)  # the best on top
