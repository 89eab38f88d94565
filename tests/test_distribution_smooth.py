"""``method="smooth"``: min-max's actuator rating within a margin, continuous torques along a
path, a lower 2-norm at every sample (issue 10, item 4)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import pkmtorque as pk
from lp_oracle import qp_box_norm
from pkmtorque import plots, studies
from pkmtorque.cli import main
from pkmtorque.distribution import METHODS, distribute
from pkmtorque.distribution.smooth import DEFAULT_MARGIN
from pkmtorque.errors import InputError


@pytest.fixture(scope="module")
def circle4():
    """The bundled 4-RRR study circle (min-max jumps by about twice its peak there)."""
    mech = pk.load("4rrr")
    spec = studies.study_spec(mech)
    path, _ = spec.build_path(mech)
    res = pk.track(mech, path.poses)
    return np.asarray(res.j), np.broadcast_to(np.asarray(spec.wrench, float), (len(res.j), 3))


def _jump(tau):
    return float(np.abs(np.diff(tau, axis=0)).max())


@pytest.mark.parametrize("margin", [None, 0.0, 0.05, 0.3])
def test_rating_within_the_margin_and_lower_norm_everywhere(circle4, margin):
    j, w = circle4
    mm = distribute(j, w)
    sm = distribute(j, w, "smooth", margin=margin)
    T = mm.objective.max()
    g = DEFAULT_MARGIN if margin is None else margin
    assert T * (1 - 1e-12) <= sm.objective.max() <= (1 + g) * T * (1 + 1e-12)
    assert np.all(sm.objective <= (1 + g) * T * (1 + 1e-12))
    norms = np.linalg.norm(sm.tau, axis=1)
    assert np.all(norms <= np.linalg.norm(mm.tau, axis=1) * (1 + 1e-12))  # so a lower RMS
    assert sm.feasible.all() and sm.residual.max() <= 1e-13
    assert sm.lower_bound is None and sm.bounds_enforced is None


def test_each_sample_is_the_least_norm_point_of_its_box(circle4):
    j, w = circle4
    sm = distribute(j, w, "smooth", margin=0.05)
    cap = 1.05 * distribute(j, w).objective.max()
    for k in range(0, len(j), 17):
        x = qp_box_norm(j[k], w[k], -cap, cap)
        np.testing.assert_allclose(sm.tau[k], x, rtol=0, atol=1e-7 * cap)


def test_smooth_torques_are_continuous_and_min_max_ones_jump(circle4):
    """Halving the step halves smooth's largest jump (continuity); min-max's stays about
    twice its peak (the optimal vertex switches)."""
    j, w = circle4
    mm, sm = distribute(j, w), distribute(j, w, "smooth")
    peak = mm.max_abs.max()
    assert _jump(mm.tau) > 1.5 * peak
    assert _jump(sm.tau) < 0.2 * peak
    mech = pk.load("4rrr")
    spec = studies.study_spec(mech)
    fine, _ = studies.make_path(mech, samples=4 * len(j), **spec.path)
    res = pk.track(mech, fine.poses)
    jf = np.asarray(res.j)
    wf = np.broadcast_to(w[0], (len(jf), 3))
    assert _jump(distribute(jf, wf).tau) > 1.5 * peak
    assert _jump(distribute(jf, wf, "smooth").tau) < 0.5 * _jump(sm.tau)


def test_smooth_honours_bounds_and_keeps_infeasible_samples_least_violating():
    rng = np.random.default_rng(4)
    js, ws = rng.normal(size=(30, 3, 5)), rng.normal(size=(30, 3))
    free = distribute(js, ws)
    lo, hi = np.full(5, -np.inf), np.full(5, np.inf)
    lo[:3], hi[:3] = -0.2 * np.median(free.max_abs), 0.2 * np.median(free.max_abs)
    mm = distribute(js, ws, lower=lo, upper=hi)
    sm = distribute(js, ws, "smooth", lower=lo, upper=hi)
    assert sm.bounds_enforced is True
    np.testing.assert_array_equal(sm.feasible, mm.feasible)
    assert np.all(sm.tau[:, :3] <= hi[:3]) and np.all(sm.tau[:, :3] >= lo[:3])
    bad = ~mm.feasible
    assert bad.any() and sm.feasible.any()
    np.testing.assert_allclose(sm.tau[bad], mm.tau[bad])
    T = mm.objective[mm.feasible].max()
    assert np.all(sm.objective[sm.feasible] <= (1 + DEFAULT_MARGIN) * T * (1 + 1e-12))


@pytest.mark.parametrize("bad", [-0.1, np.nan, np.inf, 11.0, "0.1", True])
def test_margin_is_checked(bad):
    with pytest.raises(InputError) as exc:
        distribute(np.eye(2, 3), [1.0, 2.0], "smooth", margin=bad)
    assert exc.value.key == "margin"


@pytest.mark.parametrize("method", [m for m in METHODS if m != "smooth"])
def test_margin_is_smooth_s_parameter_only(method):
    with pytest.raises(InputError, match="margin is a parameter of 'smooth' only") as exc:
        distribute(np.array([[1.0, 0.0, 1.0], [0.0, 1.0, 1.0]]), [1.0, 2.0], method, margin=0.1)
    assert exc.value.key == "margin" and exc.value.valid == ["smooth"]


def test_smooth_is_registered_for_the_faces():
    rec = METHODS["smooth"]
    assert rec.bounds and rec.label == "smooth min-max" and rec.color.startswith("#")
    assert rec.color not in {r.color for n, r in METHODS.items() if n != "smooth"}
    assert rec.parameters == ("margin", "weights")


def test_smooth_in_the_trajectory_report_json_and_figures(capsys, tmp_path):
    fig = tmp_path / "profiles.png"
    code = main(
        ["trajectory", "4rrr", "--circle", "0.12,0.06,0.04", "--samples", "90",
         "--wrench=-1,-1,0", "--methods", "minmax,smooth", "--plot", str(fig)]
    )  # fmt: skip
    out, err = capsys.readouterr()
    assert code == 0, err
    assert "smooth min-max" in out and fig.stat().st_size > 10_000
    code = main(
        ["trajectory", "4rrr", "--circle", "0.12,0.06,0.04", "--samples", "90",
         "--wrench=-1,-1,0", "--methods", "minmax,smooth", "--json"]
    )  # fmt: skip
    out, err = capsys.readouterr()
    data = json.loads(out)
    assert code == 0 and data["methods"] == ["minmax", "smooth"]
    mm, sm = data["max_abs"]["minmax"], data["max_abs"]["smooth"]
    assert mm <= sm <= (1 + DEFAULT_MARGIN) * mm * (1 + 1e-12)
    assert set(data["peaks"]["smooth"]) == {"A1", "A2", "A3", "A4"}
    mech = pk.load("4rrr")
    path, info = studies.make_path(mech, circle=[0.12, 0.06, 0.04], samples=90)
    st = studies.run_path(mech, path, [-1, -1, 0], methods=("minmax", "smooth"), info=info)
    assert st.max_abs["smooth"] <= (1 + DEFAULT_MARGIN) * st.max_abs["minmax"] * (1 + 1e-12)
    legend = [t.get_text() for t in plots.figure_profiles(st).legends[0].get_texts()]
    assert "smooth min-max" in legend


def test_the_path_commands_take_the_margin(capsys):
    base = ["trajectory", "4rrr", "--circle", "0.12,0.06,0.04", "--samples", "90",
            "--wrench=-1,-1,0", "--json"]  # fmt: skip
    peaks = {}
    for margin in ("0", "0.1"):
        code = main([*base, "--methods", "minmax,smooth", "--margin", margin])
        out, err = capsys.readouterr()
        assert code == 0, err
        data = json.loads(out)
        assert data["margin"] == float(margin)
        peaks[margin] = data["max_abs"]
    mm = peaks["0"]["minmax"]
    assert peaks["0"]["smooth"] == pytest.approx(mm, rel=1e-9)
    assert mm * 1.02 < peaks["0.1"]["smooth"] <= 1.1 * mm * (1 + 1e-12)
    # a margin without a method that takes one, or out of range: one line naming the option
    for extra in (
        ["--methods", "minmax", "--margin", "0.1"],
        ["--methods", "smooth", "--margin", "-1"],
    ):
        code = main([*base, *extra])
        _, err = capsys.readouterr()
        assert code == 2 and err.startswith("error: --margin:") and err.count("\n") == 1


def test_smooth_rates_by_the_weights(circle4):
    j, w = circle4
    s = np.array([1.0, 2.0, 0.5, 1.5])
    mm = distribute(j, w, weights=s)
    sm = distribute(j, w, "smooth", weights=s, margin=0.05)
    T = mm.objective.max()
    assert np.all(np.abs(sm.tau) / s <= 1.05 * T * (1 + 1e-9))
    assert np.all(sm.residual <= 1e-12)
    # unweighted, the same path is rated differently: the weights are read
    assert not np.allclose(distribute(j, w, "smooth", margin=0.05).tau, sm.tau)
