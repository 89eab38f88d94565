"""pkmtorque.plots: the Fig. 4/5-style figures and the bar chart are real, non-blank PNGs."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

import pkmtorque as pk
from pkmtorque import plots, studies
from pkmtorque.errors import InputError

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def study2():
    mech = pk.load("2rrr")
    path, info = studies.make_path(mech, circle=[0.28, 0.29, 0.01], samples=72, hold={"rz": 0.0})
    return studies.run_path(mech, path, [-1, -1, 0], info=info)


@pytest.fixture(scope="module")
def study3():
    mech = pk.load("3rrr")
    path, info = studies.make_path(mech, circle=[0.2, 0.144, 0.05], samples=72)
    return studies.run_path(mech, path, [-1, -1], info=info)


def assert_real_png(path, min_size=(400, 300)):
    """A valid PNG, not blank: many non-white pixels and several colours."""
    data = path.read_bytes()
    assert data.startswith(PNG_MAGIC)
    with Image.open(path) as im:
        im.verify()
    with Image.open(path) as im:
        assert im.size[0] >= min_size[0] and im.size[1] >= min_size[1]
        px = np.asarray(im.convert("RGB"), dtype=float)
    background = np.all(px > 245, axis=2)
    assert 0.02 < 1 - background.mean() < 0.9  # ink, but not a filled rectangle
    assert px.std() > 20
    colourful = np.ptp(px, axis=2) > 60  # saturated pixels: the coloured lines/bars
    assert colourful.mean() > 0.002


def test_c_profile_png(study2, tmp_path):
    k = study2.peak_sample["minmax"]
    prof = studies.c_profile(study2.j[k], study2.wrench_at(k))
    f = plots.plot_c_profile(
        prof, tmp_path / "fig4.png", actuated=study2.actuated, scale=1e3, unit="N·mm", title="2-RRR"
    )
    assert f == tmp_path / "fig4.png"
    assert_real_png(f)
    fig = plots.figure_c_profile(prof, scale=1e3, unit="N·mm", title="t")
    ax_a, ax_b = fig.axes
    assert "N·mm" in ax_a.get_ylabel() and "N·mm" in ax_b.get_xlabel()
    assert ax_a.get_title().startswith("(a)") and ax_b.get_title().startswith("(b)")
    labels = fig.legends[0].get_texts()
    assert any("optimum c*" in t.get_text() for t in labels)


def test_profiles_png(study2, study3, tmp_path):
    f = plots.plot_profiles(study2, tmp_path / "fig5.png", scale=1e3, unit="N·mm", title="2-RRR")
    assert_real_png(f)
    fig = plots.figure_profiles(study2, scale=1e3, unit="N·mm")
    axes = [a for a in fig.axes if a.get_visible()]
    assert len(axes) == 4
    assert [a.get_title() for a in axes] == [f"actuator {a}" for a in study2.actuated]
    assert axes[-1].get_xlabel() == "angle on the circle [deg]"
    assert all("[N·mm]" in a.get_ylabel() for a in axes)
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "minimum-norm" in legend and "min-max" in legend
    assert not any(t == "non-redundant" for t in legend)  # Fig. 5(a) leaves it out
    # all methods when asked; three actuators: three panels, no empty one, the third one
    # spanning the bottom row; tick labels on every panel (A1 too)
    fig = plots.figure_profiles(study3, methods=list(study3.defined))
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "non-redundant" in legend
    assert len(fig.axes) == 3 and all(a.get_visible() for a in fig.axes)
    assert [a.get_xlabel() for a in fig.axes] == ["", "", "angle on the circle [deg]"]
    plots.render_figure(fig)  # draws the tick labels
    for ax in fig.axes:
        shown = [t.get_text() for t in ax.get_xticklabels() if t.get_visible()]
        assert any(shown), ax.get_title()
    top_left, top_right, bottom = (a.get_position() for a in fig.axes)
    assert bottom.x0 <= top_left.x0 + 1e-9 and bottom.x1 >= top_right.x1 - 1e-9
    assert_real_png(plots.plot_profiles(study3, tmp_path / "fig5_3.png"))
    with pytest.raises(InputError):
        plots.figure_profiles(study3, methods=["weighted"])


def test_peaks_png(study2, study3, tmp_path):
    paper = {"nonredundant": 216.9, "minnorm": 70.48, "minmax": 64.01}
    f = plots.plot_peaks(
        study2.max_abs,
        tmp_path / "bars.png",
        paper,
        scale=1e3,
        unit="N·mm",
        title="2-RRR",
        rates=study2.rates("minmax"),
        paper_rates={"minmax": 100.0},
    )
    assert_real_png(f)
    fig = plots.figure_peaks(study2.max_abs, paper, scale=1e3, unit="N·mm")
    ax = fig.axes[0]
    assert len(ax.patches) == 6 and "N·mm" in ax.get_ylabel()
    texts = [t.get_text() for t in ax.texts]
    assert "216.9" in texts and f"{study2.max_abs['minmax'] * 1e3:.4g}" in texts
    # one bar far above the rest: the axis is cut and the value written on it
    fig = plots.figure_peaks(
        study3.max_abs, {"minnorm": 400.9, "minmax": 368.7}, scale=1e3, unit="N·mm"
    )
    ax = fig.axes[0]
    assert ax.get_ylim()[1] < study3.max_abs["nonredundant"] * 1e3
    assert any("axis cut" in t.get_text() for t in ax.texts)
    assert_real_png(plots.plot_peaks(study3.max_abs, tmp_path / "bars3.png"))


def test_png_written_whole_or_not_at_all(study2, tmp_path, monkeypatch):
    f = tmp_path / "fig5.png"
    f.write_bytes(b"old")
    from matplotlib.figure import Figure

    def broken(self, *a, **k):
        raise RuntimeError("renderer crashed")

    monkeypatch.setattr(Figure, "savefig", broken)
    with pytest.raises(RuntimeError):
        plots.plot_profiles(study2, f)
    assert f.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig5.png"]
    monkeypatch.undo()
    with pytest.raises(InputError, match="does not exist"):
        plots.plot_profiles(study2, tmp_path / "missing" / "x.png")
    plots.plot_profiles(study2, f)
    assert f.read_bytes().startswith(PNG_MAGIC)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig5.png"]


@pytest.mark.parametrize(
    "suffix, magic", [(".png", PNG_MAGIC), (".PDF", b"%PDF"), (".svg", b"<?xml")]
)
def test_format_follows_the_suffix(study3, tmp_path, suffix, magic):
    f = plots.plot_peaks(study3.max_abs, tmp_path / f"bars{suffix}")
    assert f.read_bytes().startswith(magic)


@pytest.mark.parametrize("name", ["bars.txt", "bars.jpg", "bars"])
def test_unknown_figure_format_is_refused(study3, tmp_path, name):
    with pytest.raises(InputError, match=r"unknown figure format.*\.png, \.pdf, \.svg"):
        plots.plot_peaks(study3.max_abs, tmp_path / name)
    assert list(tmp_path.iterdir()) == []


def test_duty_png(study2, tmp_path):
    mech = pk.load("dual_ur5")
    path, info = studies.make_path(mech, circle=[0.0, 0.0, 0.05], samples=48, period=2.0)
    st = studies.run_path(mech, path, [0] * 6, "minnorm,minmax", info=info, gravity=mech.gravity)
    fig = plots.figure_duty(st, title="dual UR5")
    axes = fig.get_axes()
    assert len(axes) == 4
    labels = [ax.get_ylabel() for ax in axes]
    assert labels == [
        "RMS effort [N·m]",
        "positive work per cycle [J]",
        "effort [N·m]",
        "|force| [N]",
    ]
    assert axes[2].get_xlabel() == "speed [rad/s]" and axes[3].get_xlabel() == "time [s]"
    # the legends carry every actuator and loop
    names = {t.get_text() for t in axes[2].get_legend().get_texts()}
    assert names == set(mech.actuated)
    assert {t.get_text() for t in axes[3].get_legend().get_texts()} == {"left_weld", "right_weld"}
    out = tmp_path / "duty.png"
    plots.save_figure(fig, out)
    assert_real_png(out)
    with pytest.raises(InputError) as e:
        plots.figure_duty(study2)  # an untimed study has no duty figures
    assert e.value.key == "study"


def _named_texts_inside(fig) -> list[str]:
    """The titles, axis labels and legend entries that reach outside the figure."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    box = fig.bbox
    texts = list(fig.texts)
    for ax in fig.axes:
        texts += [ax.title, ax.xaxis.label, ax.yaxis.label]
    for legend in fig.legends + [ax.get_legend() for ax in fig.axes if ax.get_legend()]:
        texts += list(legend.get_texts())
    out = []
    for t in texts:
        if not t.get_visible() or not t.get_text().strip():
            continue
        e = t.get_window_extent(renderer)
        if e.x0 < box.x0 - 0.5 or e.x1 > box.x1 + 0.5 or e.y0 < box.y0 - 0.5 or e.y1 > box.y1 + 0.5:
            out.append(t.get_text())
    return out


def test_long_names_are_never_clipped(study3):
    """A long mechanism name and long actuator names: every title, label and legend entry
    stays inside the figure, whole (wrapped, not cut)."""
    import dataclasses

    long = tuple(f"left_arm_actuator_with_a_long_name_{k}" for k in range(3))
    st = dataclasses.replace(study3, actuated=long)
    title = "planar 4-RPR with a long descriptive name, as users write them: peak occurs here"
    k = st.peak_sample["minmax"]
    prof = studies.c_profile(st.j[k], st.wrench_at(k))
    figures = [
        plots.figure_c_profile(prof, actuated=long, title=title + " " + title),
        plots.figure_profiles(st, title=title + " " + title),
        plots.figure_peaks(st.max_abs, title=title),
    ]
    overflowing = []
    for fig in figures:
        overflowing += _named_texts_inside(fig)  # as built, before the fitting
        plots.render_figure(fig)
        assert _named_texts_inside(fig) == []
        titles = list(fig.texts) + [ax.title for ax in fig.axes]
        words = " ".join(t.get_text() for t in titles).split()
        for w in ("planar", "4-RPR", "descriptive", "occurs"):
            assert w in words  # wrapped whole words, nothing cut away
    assert any(
        "left_arm_actuator_with_a_long_name_2" in t.get_text()
        for t in figures[0].legends[0].get_texts()
    )
